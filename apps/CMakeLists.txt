# Every apps/<tool>/ folder with a CMakeLists.txt is one executable (phaselead-<tool>).
file(GLOB PHASELEAD_APP_DIRS LIST_DIRECTORIES true CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*)
foreach(dir IN LISTS PHASELEAD_APP_DIRS)
  if(IS_DIRECTORY ${dir} AND EXISTS ${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
