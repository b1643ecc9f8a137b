# A downstream project using only the *installed* header-only core (run by tests/consumer/run.cmake,
# configured with FCL made unfindable): find_package(sbmpc COMPONENTS core) must need Eigen3 only.
cmake_minimum_required(VERSION 3.22)
project(sbmpc_core_consumer LANGUAGES CXX)
find_package(sbmpc 0.1 CONFIG REQUIRED COMPONENTS core)
if(TARGET sbmpc::sbmpc OR TARGET fcl OR TARGET nlohmann_json::nlohmann_json)
  message(FATAL_ERROR "COMPONENTS core loaded the full library or its dependencies")
endif()
get_target_property(core_options sbmpc::core INTERFACE_COMPILE_OPTIONS)
if(NOT core_options MATCHES "-ffp-contract=off")
  message(FATAL_ERROR "sbmpc::core does not carry -ffp-contract=off: ${core_options}")
endif()
add_executable(core_consumer main.cpp)
target_link_libraries(core_consumer PRIVATE sbmpc::core)
