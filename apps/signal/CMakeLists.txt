add_executable(phaselead-signal main.cpp)
target_link_libraries(phaselead-signal PRIVATE phaselead_tools)
install(TARGETS phaselead-signal)
