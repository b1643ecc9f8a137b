find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(sbmpc_catch_main OBJECT catch_main.cpp)
target_link_libraries(sbmpc_catch_main PUBLIC Catch2::Catch2)

# One executable per area so the areas compile in parallel.
function(sbmpc_add_test name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sbmpc sbmpc_catch_main Catch2::Catch2 sbmpc_warnings)
  target_compile_definitions(${name} PRIVATE
    SBMPC_SHARED_DIR="${CMAKE_SOURCE_DIR}/../shared"
    SBMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}:")
endfunction()

sbmpc_add_test(test_core test_halton.cpp test_heap.cpp test_grid.cpp test_search.cpp)
sbmpc_add_test(test_models test_kinematic2d.cpp)
sbmpc_add_test(test_collision test_collision.cpp)
sbmpc_add_test(test_io test_scenario.cpp)
