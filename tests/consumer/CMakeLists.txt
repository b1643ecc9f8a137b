# A downstream project using the *installed* sbmpc package (run by tests/consumer/run.cmake).
cmake_minimum_required(VERSION 3.22)
project(sbmpc_consumer LANGUAGES CXX)
find_package(sbmpc 0.1 CONFIG REQUIRED)
add_executable(consumer main.cpp)
target_link_libraries(consumer PRIVATE sbmpc::sbmpc)
