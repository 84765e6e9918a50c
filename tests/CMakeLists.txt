find_package(GTest REQUIRED)
include(GoogleTest)

# Test helpers: allocation counter (malloc hook) and matrix comparisons.
add_library(phaselead_alloc_counter STATIC support/alloc_counter.cpp)
target_include_directories(phaselead_alloc_counter PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/support)
add_library(phaselead_test_support INTERFACE)
target_include_directories(phaselead_test_support INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/support)
target_link_libraries(phaselead_test_support INTERFACE phaselead::phaselead phaselead_alloc_counter
                      GTest::gtest GTest::gtest_main)

# Every tests/test_*.cpp is one test executable; each gtest case is one ctest test.
# A test that needs the tools' support library (src/) is named test_tools_*.cpp.
file(GLOB PHASELEAD_TEST_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/test_*.cpp)
foreach(src IN LISTS PHASELEAD_TEST_SOURCES)
  get_filename_component(name ${src} NAME_WE)
  if(name MATCHES "^test_tools_" AND NOT TARGET phaselead_tools)
    continue()
  endif()
  add_executable(${name} ${src})
  target_link_libraries(${name} PRIVATE phaselead_test_support)
  if(name MATCHES "^test_tools_")
    target_link_libraries(${name} PRIVATE phaselead_tools)
  endif()
  # A test binary that a script drives with its input (marker line "// ctest: driven by ...")
  # is built but not registered on its own.
  file(STRINGS ${src} driven REGEX "^// ctest: driven by ")
  if(NOT driven)
    gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
  endif()
endforeach()

# Shell/CMake-driven tests (integration, install, apps) live in their own files.
file(GLOB PHASELEAD_TEST_CMAKE CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.tests.cmake)
foreach(f IN LISTS PHASELEAD_TEST_CMAKE)
  include(${f})
endforeach()
