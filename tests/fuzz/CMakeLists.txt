# Fuzzing (issue 12): one harness per input boundary, a committed seed corpus per harness.
#  * Every build (any compiler): fuzz_replay_<name> runs the harness once per corpus file; ctest
#    `fuzz.replay.<name>` replays tests/fuzz/corpus/<name>/ on every run (no clang needed).
#  * The `fuzz` preset (clang, -DPHASELEAD_FUZZ=ON, ASan + UBSan): fuzz_<name> are libFuzzer
#    binaries; bench/fuzz_harnesses.sh fuzzes each for a set time and reports executions/crashes.
option(PHASELEAD_FUZZ "Build the libFuzzer harnesses (clang; configure with the 'fuzz' preset)" OFF)
set(PHASELEAD_FUZZ_HARNESSES message_decode toml_loaders csv_reader)
foreach(h IN LISTS PHASELEAD_FUZZ_HARNESSES)
  add_executable(fuzz_replay_${h} fuzz_${h}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${h} PRIVATE phaselead_tools)
  target_include_directories(fuzz_replay_${h} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
  add_test(NAME fuzz.replay.${h} COMMAND fuzz_replay_${h} ${CMAKE_CURRENT_SOURCE_DIR}/corpus/${h})
  set_tests_properties(fuzz.replay.${h} PROPERTIES LABELS fuzz TIMEOUT 60)
  if(PHASELEAD_FUZZ)
    if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
      message(FATAL_ERROR "PHASELEAD_FUZZ needs clang (libFuzzer): use the 'fuzz' preset")
    endif()
    add_executable(fuzz_${h} fuzz_${h}.cpp)
    target_link_libraries(fuzz_${h} PRIVATE phaselead_tools)
    target_include_directories(fuzz_${h} PRIVATE ${CMAKE_CURRENT_SOURCE_DIR})
    target_link_options(fuzz_${h} PRIVATE -fsanitize=fuzzer)
  endif()
endforeach()
