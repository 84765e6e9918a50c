cmake_minimum_required(VERSION 3.25)
project(phaselead VERSION 0.1.0 LANGUAGES CXX
        DESCRIPTION "Phase-lead delay compensation (R-BMFLC) and passivity control for haptic teleoperation")

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
list(APPEND CMAKE_MODULE_PATH ${CMAKE_CURRENT_SOURCE_DIR}/cmake)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

option(PHASELEAD_BUILD_APPS "Build the executables (needs CLI11, toml++, fmt, nlohmann-json, NLopt, LCM)" ON)
option(PHASELEAD_BUILD_TESTS "Build the ctest suite (needs GoogleTest)" ON)
option(PHASELEAD_BUILD_BENCH "Build the microbenchmarks (needs Google Benchmark)" ON)

find_package(Eigen3 3.3 REQUIRED NO_MODULE)

# ---- the header-only library -------------------------------------------------------------
add_library(phaselead INTERFACE)
add_library(phaselead::phaselead ALIAS phaselead)
target_include_directories(phaselead INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_compile_features(phaselead INTERFACE cxx_std_20)
target_link_libraries(phaselead INTERFACE Eigen3::Eigen)
find_package(Threads REQUIRED)
target_link_libraries(phaselead INTERFACE Threads::Threads)

configure_file(cmake/version.hpp.in ${CMAKE_CURRENT_BINARY_DIR}/generated/phaselead/version.hpp @ONLY)
target_include_directories(phaselead INTERFACE $<BUILD_INTERFACE:${CMAKE_CURRENT_BINARY_DIR}/generated>)

install(TARGETS phaselead EXPORT phaseleadTargets COMPONENT library)
install(DIRECTORY include/phaselead DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} COMPONENT library)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/generated/phaselead/version.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/phaselead COMPONENT library)
set(PHASELEAD_CMAKE_DIR ${CMAKE_INSTALL_DATADIR}/cmake/phaselead) # arch-independent: header-only
install(EXPORT phaseleadTargets NAMESPACE phaselead:: DESTINATION ${PHASELEAD_CMAKE_DIR} COMPONENT library)
configure_package_config_file(cmake/phaseleadConfig.cmake.in
  ${CMAKE_CURRENT_BINARY_DIR}/phaseleadConfig.cmake INSTALL_DESTINATION ${PHASELEAD_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/phaseleadConfigVersion.cmake
  COMPATIBILITY SameMinorVersion ARCH_INDEPENDENT)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/phaseleadConfig.cmake
              ${CMAKE_CURRENT_BINARY_DIR}/phaseleadConfigVersion.cmake
        DESTINATION ${PHASELEAD_CMAKE_DIR} COMPONENT library)

# ---- tools, tests, benchmarks ------------------------------------------------------------
if(PHASELEAD_BUILD_APPS)
  add_subdirectory(src)
  add_subdirectory(apps)
endif()
if(PHASELEAD_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(PHASELEAD_BUILD_BENCH)
  add_subdirectory(bench)
endif()
if(PHASELEAD_BUILD_APPS)
  add_subdirectory(tests/fuzz)  # corpus replay in every build; libFuzzer binaries with the 'fuzz' preset
endif()
