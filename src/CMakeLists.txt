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
# fmt's and toml++'s compiled parts are in phaselead_tools (third_party/*.cpp), so the tools
# need neither shared library (the linker's --as-needed drops them). An executable with the
# target property PHASELEAD_SELF_CONTAINED (phaselead-sim) links statically: the dependencies
# Debian ships only as shared libraries (NLopt, LCM; libsodium, fmt, toml++ as linked here)
# leave its link line, and the linker names any symbol it would still need from them.
set(PHASELEAD_SHARED_OK "$<NOT:$<BOOL:$<TARGET_PROPERTY:PHASELEAD_SELF_CONTAINED>>>")
set(PHASELEAD_SELF_CONTAINED "$<BOOL:$<TARGET_PROPERTY:PHASELEAD_SELF_CONTAINED>>")
target_link_libraries(phaselead_tools PUBLIC phaselead::phaselead CLI11::CLI11 nlohmann_json::nlohmann_json
                      "$<${PHASELEAD_SHARED_OK}:tomlplusplus::tomlplusplus;fmt::fmt;NLopt::nlopt>")
target_compile_definitions(phaselead_tools PUBLIC  # what the two targets above define, for the self-contained
                           "$<${PHASELEAD_SELF_CONTAINED}:TOML_HEADER_ONLY=0;TOML_SHARED_LIB=1;FMT_SHARED>")
target_link_libraries(phaselead_tools PRIVATE "$<${PHASELEAD_SHARED_OK}:PkgConfig::SODIUM>")
target_compile_definitions(phaselead_tools PUBLIC
  PHASELEAD_SOURCE_DIR="${PROJECT_SOURCE_DIR}")

# LCM message types and their generated C++ headers (see src/lcmtypes/).
if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/lcmtypes/CMakeLists.txt)
  add_subdirectory(lcmtypes)
endif()

# The Python module `phaselead` (pybind11), when pybind11 and the interpreter's headers exist.
add_subdirectory(python)
