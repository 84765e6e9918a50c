# A robot controller that uses the installed library: the install/export test.
cmake_minimum_required(VERSION 3.25)
project(phaselead_downstream LANGUAGES CXX)
find_package(phaselead 0.1 CONFIG REQUIRED)
add_executable(ctrl main.cpp)
target_link_libraries(ctrl PRIVATE phaselead::phaselead)
# The user's own 3-DOF arms as leader and follower at 1 kHz, nothing of the simulator linked in.
add_executable(arm3d arm3d.cpp)
target_link_libraries(arm3d PRIVATE phaselead::phaselead)
