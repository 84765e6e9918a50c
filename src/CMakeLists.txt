# Support code for the executables (not part of the header-only library): CSV and scenario-file
# I/O, CLI helpers, JSON summaries, LCM message types. Compiled once into phaselead_tools.
find_package(CLI11 CONFIG REQUIRED)
find_package(tomlplusplus CONFIG REQUIRED)
find_package(fmt CONFIG REQUIRED)
find_package(nlohmann_json CONFIG REQUIRED)
find_package(NLopt CONFIG REQUIRED)
# libsodium (Debian libsodium-dev): message authentication of the distributed processes
# (src/transport/message_auth.*). Only the tools link it; the header-only library does not.
find_package(PkgConfig REQUIRED)
pkg_check_modules(SODIUM REQUIRED IMPORTED_TARGET libsodium)

file(GLOB PHASELEAD_TOOLS_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*/*.cpp)
list(FILTER PHASELEAD_TOOLS_SOURCES EXCLUDE REGEX "^${CMAKE_CURRENT_SOURCE_DIR}/python/")  # the Python module, below
add_library(phaselead_tools STATIC ${PHASELEAD_TOOLS_SOURCES})
target_include_directories(phaselead_tools PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(phaselead_tools PUBLIC phaselead::phaselead CLI11::CLI11
                      tomlplusplus::tomlplusplus fmt::fmt nlohmann_json::nlohmann_json NLopt::nlopt)
target_link_libraries(phaselead_tools PRIVATE PkgConfig::SODIUM)
target_compile_definitions(phaselead_tools PUBLIC
  PHASELEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# LCM message types and their generated C++ headers (see src/lcmtypes/).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/CMakeLists.txt)
  add_subdirectory(lcmtypes)
endif()

# The Python module `phaselead` (pybind11), when pybind11 and the interpreter's headers exist.
add_subdirectory(python)
