find_package(benchmark REQUIRED)
function(sbmpc_add_benchmark name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sbmpc benchmark::benchmark benchmark::benchmark_main sbmpc_warnings)
  target_compile_definitions(${name} PRIVATE SBMPC_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data")
endfunction()
sbmpc_add_benchmark(bench_collision bench_collision.cpp)
sbmpc_add_benchmark(bench_models bench_models.cpp)
sbmpc_add_benchmark(bench_planner bench_planner.cpp)
sbmpc_add_benchmark(bench_nps_planning bench_nps_planning.cpp)
sbmpc_add_benchmark(bench_kinematic3d bench_kinematic3d.cpp)
sbmpc_add_benchmark(bench_closed_loop bench_closed_loop.cpp)

# Section 4.1 head-to-head (Tables 4.3 / 4.4): SBMPC vs NMPC (SQP, GA) vs OMPL.
add_subdirectory(baselines)
add_executable(compare_sec_4_1 compare_sec_4_1.cpp)
target_link_libraries(compare_sec_4_1 PRIVATE sbmpc_baselines $<TARGET_NAME_IF_EXISTS:sbmpc_baselines_nmpc>
                      $<TARGET_NAME_IF_EXISTS:sbmpc_baselines_ompl> sbmpc_warnings)
target_compile_definitions(compare_sec_4_1 PRIVATE SBMPC_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
                           SBMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
if(SBMPC_BUILD_TESTS)
  # Smoke run: every built method on two scenarios of each family, generated and read back;
  # fails unless each method solves as many as listed (--expect FAMILY.METHOD=N). The methods
  # that stop on a wall-clock limit without a solution (OMPL SST on table-4.4: no path in 2 s)
  # are left out, their count depends on the machine's load.
  set(_cmp_expect --expect table-4.3.sbmpc=2,table-4.4.sbmpc=2)
  if(SBMPC_HAVE_NMPC)
    list(APPEND _cmp_expect --expect table-4.3.mpc_sq=1,table-4.3.mpc_ga1=1,table-4.3.mpc_ga2=2
         --expect table-4.4.mpc_sq=0,table-4.4.mpc_ga1=0,table-4.4.mpc_ga2=1)
  endif()
  if(SBMPC_HAVE_OMPL)
    list(APPEND _cmp_expect --expect table-4.3.sst=2,table-4.3.rrt=2,table-4.3.kpiece1=2
         --expect table-4.4.rrt=2,table-4.4.kpiece1=2)
  endif()
  add_test(NAME compare_sec_4_1:smoke
           COMMAND compare_sec_4_1 --count 2 --ompl-time-limit 2 --generate ${CMAKE_CURRENT_BINARY_DIR}/cmp_gen
                   --out ${CMAKE_CURRENT_BINARY_DIR}/cmp_out --no-plot ${_cmp_expect})
  add_test(NAME compare_sec_4_1:bad_argument COMMAND compare_sec_4_1 --count zero)
  set_tests_properties(compare_sec_4_1:bad_argument PROPERTIES WILL_FAIL ON)
endif()

# Issue 11: load and plan time and peak memory against obstacle count (200k spheres, 50k-vertex polygon).
add_executable(scale_report scale_report.cpp)
target_link_libraries(scale_report PRIVATE sbmpc sbmpc_warnings)
