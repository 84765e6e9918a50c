add_executable(phaselead-tune main.cpp)
target_link_libraries(phaselead-tune PRIVATE phaselead_tools)
install(TARGETS phaselead-tune)
