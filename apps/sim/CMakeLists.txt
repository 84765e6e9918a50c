add_executable(phaselead-sim main.cpp)
target_link_libraries(phaselead-sim PRIVATE phaselead_tools)
install(TARGETS phaselead-sim RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
