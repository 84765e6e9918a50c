# A robot controller that uses the installed library (issue 2: install/export test).
cmake_minimum_required(VERSION 3.25)
project(phaselead_downstream LANGUAGES CXX)
find_package(phaselead 0.1 CONFIG REQUIRED)
add_executable(ctrl main.cpp)
target_link_libraries(ctrl PRIVATE phaselead::phaselead)
