add_executable(phaselead-report main.cpp)
target_link_libraries(phaselead-report PRIVATE phaselead_tools)
install(TARGETS phaselead-report)
