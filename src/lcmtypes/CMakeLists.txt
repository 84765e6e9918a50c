# LCM message definitions (Drake conventions: utime first, seq, units in comments; variable
# arrays sized by a count field because Debian's LCM 1.3.1 has no const-sized arrays).
# Generates C++ headers <phaselead_lcm/lcmt_*.hpp> at build time: target phaselead_lcmtypes.
find_package(LCM REQUIRED)
file(GLOB PHASELEAD_LCM_FILES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/*.lcm)
lcm_generate_cpp(phaselead_lcmtypes OUTPUT_DIR ${CMAKE_CURRENT_BINARY_DIR}/include FILES ${PHASELEAD_LCM_FILES})
target_link_libraries(phaselead_tools PUBLIC phaselead_lcmtypes)
install(FILES ${PHASELEAD_LCM_FILES} DESTINATION ${CMAKE_INSTALL_DATADIR}/phaselead/lcmtypes)
