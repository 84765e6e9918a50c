add_executable(phaselead-leader main.cpp)
target_link_libraries(phaselead-leader PRIVATE phaselead_tools)
install(TARGETS phaselead-leader)
