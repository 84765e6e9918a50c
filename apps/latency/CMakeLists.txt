add_executable(phaselead-latency main.cpp)
target_link_libraries(phaselead-latency PRIVATE phaselead_tools)
install(TARGETS phaselead-latency)
