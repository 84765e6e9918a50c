add_executable(phaselead-follower main.cpp)
target_link_libraries(phaselead-follower PRIVATE phaselead_tools)
install(TARGETS phaselead-follower)
