find_package(GTest REQUIRED)
include(GoogleTest)

# Test helpers: allocation counter (malloc hook) and matrix comparisons.
add_library(phaselead_alloc_counter STATIC support/alloc_counter.cpp)
target_include_directories(phaselead_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_library(phaselead_test_support INTERFACE)
target_include_directories(phaselead_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(phaselead_test_support INTERFACE phaselead::phaselead phaselead_alloc_counter
                      GTest::gtest GTest::gtest_main)

# The tests/test_*.cpp files build into one executable per area, by file name:
#   test_tools   every test_tools_*.cpp (needs the tools' support library, src/)
#   test_library every other test_*.cpp (the header-only library alone)
# Each gtest case is still one ctest test named Suite.Case, run in its own process, so `ctest -R`
# selects as before; one executable per area links gtest and the tools once, not once per file.
# On their own executable, named after the file: a test that a script drives with its input
# (marker line "// ctest: driven by ..."; built, not registered) and the files listed here:
#   test_tools_golden  the README's regenerate command runs it alone
# -DPHASELEAD_TEST_PER_FILE=ON builds one executable per file (to rebuild one test alone).
option(PHASELEAD_TEST_PER_FILE "One test executable per tests/test_*.cpp instead of one per area" OFF)
# The area executables compile as unity builds (CMake's UNITY_BUILD: batches of
# PHASELEAD_TEST_UNITY_BATCH files in one translation unit), so gtest, Eigen and the library's
# templates are parsed and instantiated once per batch instead of once per file. File-local
# helpers (anonymous namespaces) must therefore have names unique across tests/test_*.cpp.
option(PHASELEAD_TEST_UNITY "Compile the area test executables as unity builds" ON)
set(PHASELEAD_TEST_UNITY_BATCH 8 CACHE STRING "Test files per unity translation unit")
set(PHASELEAD_STANDALONE_TESTS test_tools_golden)

function(phaselead_add_test_executable name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE phaselead_test_support)
  if(name MATCHES "^test_tools")
    target_link_libraries(${name} PRIVATE phaselead_tools)
  endif()
endfunction()

file(GLOB PHASELEAD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
set(PHASELEAD_TEST_GROUPS)
foreach(src IN LISTS PHASELEAD_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_tools_" AND NOT TARGET phaselead_tools)
    continue()
  endif()
  file(STRINGS ${src} driven REGEX "^// ctest: driven by ")
  if(driven OR PHASELEAD_TEST_PER_FILE OR name IN_LIST PHASELEAD_STANDALONE_TESTS)
    phaselead_add_test_executable(${name} ${src})
    if(NOT driven)
      gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
    endif()
    continue()
  endif()
  if(name MATCHES "^test_tools_")
    set(group test_tools)
  else()
    set(group test_library)
  endif()
  list(APPEND PHASELEAD_TEST_GROUPS ${group})
  list(APPEND PHASELEAD_TEST_GROUP_${group} ${src})
endforeach()
list(REMOVE_DUPLICATES PHASELEAD_TEST_GROUPS)
foreach(group IN LISTS PHASELEAD_TEST_GROUPS)
  phaselead_add_test_executable(${group} ${PHASELEAD_TEST_GROUP_${group}})
  if(PHASELEAD_TEST_UNITY)
    set_target_properties(${group} PROPERTIES UNITY_BUILD ON UNITY_BUILD_BATCH_SIZE ${PHASELEAD_TEST_UNITY_BATCH})
  endif()
  gtest_discover_tests(${group} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endforeach()

# Shell/CMake-driven tests (integration, install, apps) live in their own files.
file(GLOB PHASELEAD_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.tests.cmake)
foreach(f IN LISTS PHASELEAD_TEST_CMAKE)
  include(${f})
endforeach()
