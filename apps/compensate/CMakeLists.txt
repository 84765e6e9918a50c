add_executable(phaselead-compensate main.cpp)
target_link_libraries(phaselead-compensate PRIVATE phaselead_tools)
install(TARGETS phaselead-compensate)
