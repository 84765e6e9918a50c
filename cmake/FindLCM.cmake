# FindLCM.cmake — Lightweight Communications and Marshalling (https://lcm-proj.github.io).
#
# Provides:
#   LCM_FOUND, LCM_VERSION
#   LCM::lcm              imported target (C library + C++ header-only bindings)
#   LCM_GEN_EXECUTABLE    the lcm-gen code generator
#   lcm_generate_cpp(<target> OUTPUT_DIR <dir> FILES <a.lcm> ...)
#       generates the C++ headers at build time and defines an INTERFACE target <target>
#       exposing <dir> and LCM::lcm.
#
# LCM >= 1.4 installs lcmConfig.cmake (target lcm::lcm): that is tried first. Debian 12 ships
# LCM 1.3.1 with only a pkg-config file, the fallback.
include(FindPackageHandleStandardArgs)

if(NOT TARGET LCM::lcm)
  find_package(lcm CONFIG QUIET)
  if(lcm_FOUND AND TARGET lcm::lcm)
    add_library(LCM::lcm INTERFACE IMPORTED)
    set_target_properties(LCM::lcm PROPERTIES INTERFACE_LINK_LIBRARIES lcm::lcm)
    set(LCM_VERSION ${lcm_VERSION})
    if(TARGET lcm::lcm-gen)
      get_target_property(LCM_GEN_EXECUTABLE lcm::lcm-gen LOCATION)
    endif()
  else()
    find_package(PkgConfig QUIET)
    if(PKG_CONFIG_FOUND)
      pkg_check_modules(PC_LCM QUIET lcm)
    endif()
    find_path(LCM_INCLUDE_DIR lcm/lcm.h HINTS ${PC_LCM_INCLUDE_DIRS})
    find_library(LCM_LIBRARY NAMES lcm HINTS ${PC_LCM_LIBRARY_DIRS})
    if(PC_LCM_VERSION)
      set(LCM_VERSION ${PC_LCM_VERSION})
    endif()
    if(LCM_INCLUDE_DIR AND LCM_LIBRARY)
      add_library(LCM::lcm UNKNOWN IMPORTED)
      set_target_properties(LCM::lcm PROPERTIES
        IMPORTED_LOCATION "${LCM_LIBRARY}"
        INTERFACE_INCLUDE_DIRECTORIES "${LCM_INCLUDE_DIR}")
      # lcm links glib; pkg-config knows its transitive flags for static builds only, the shared
      # library resolves glib itself.
    endif()
  endif()
endif()

find_program(LCM_GEN_EXECUTABLE NAMES lcm-gen)
find_program(LCM_LOGGER_EXECUTABLE NAMES lcm-logger)

find_package_handle_standard_args(LCM
  REQUIRED_VARS LCM_GEN_EXECUTABLE
  VERSION_VAR LCM_VERSION)
if(LCM_FOUND AND NOT TARGET LCM::lcm)
  set(LCM_FOUND FALSE)
endif()

function(lcm_generate_cpp target)
  cmake_parse_arguments(ARG "" "OUTPUT_DIR" "FILES" ${ARGN})
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/lcmtypes)
  endif()
  set(headers)
  foreach(lcm_file IN LISTS ARG_FILES)
    get_filename_component(abs ${lcm_file} ABSOLUTE)
    # Header path: <package>/<struct>.hpp; read both from the file (one struct per file).
    file(READ ${abs} text)
    string(REGEX MATCH "package[ \t]+([A-Za-z0-9_.]+)[ \t]*;" _ "${text}")
    set(pkg ${CMAKE_MATCH_1})
    string(REGEX MATCH "struct[ \t]+([A-Za-z0-9_]+)" _ "${text}")
    set(name ${CMAKE_MATCH_1})
    string(REPLACE "." "/" pkg_dir "${pkg}")
    set(out ${ARG_OUTPUT_DIR}/${pkg_dir}/${name}.hpp)
    add_custom_command(OUTPUT ${out}
      COMMAND ${CMAKE_COMMAND} -E make_directory ${ARG_OUTPUT_DIR}
      COMMAND ${LCM_GEN_EXECUTABLE} --cpp --cpp-hpath ${ARG_OUTPUT_DIR} ${abs}
      DEPENDS ${abs}
      COMMENT "lcm-gen ${name}.lcm"
      VERBATIM)
    list(APPEND headers ${out})
  endforeach()
  add_custom_target(${target}_gen DEPENDS ${headers})
  add_library(${target} INTERFACE)
  add_dependencies(${target} ${target}_gen)
  target_include_directories(${target} INTERFACE ${ARG_OUTPUT_DIR})
  target_link_libraries(${target} INTERFACE LCM::lcm)
  set(${target}_HEADERS ${headers} PARENT_SCOPE)
endfunction()
