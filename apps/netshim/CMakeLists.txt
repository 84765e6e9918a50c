add_executable(phaselead-netshim main.cpp)
target_link_libraries(phaselead-netshim PRIVATE phaselead_tools)
install(TARGETS phaselead-netshim)
