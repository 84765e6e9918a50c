add_executable(phaselead-keygen main.cpp)
target_link_libraries(phaselead-keygen PRIVATE phaselead_tools)
install(TARGETS phaselead-keygen)
