# examples/common.hpp (header-only, shared by the examples; not installed or exported).
add_library(sbmpc_examples_common INTERFACE)
target_include_directories(sbmpc_examples_common INTERFACE ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(sbmpc_examples_common INTERFACE sbmpc)

# sbmpc_add_example(NAME SOURCE TEST_ARGS ARG...): the program NAME and, with
# SBMPC_BUILD_TESTS, the small CTest "example:NAME" running it with the ARGs.
function(sbmpc_add_example name source)
  cmake_parse_arguments(PARSE_ARGV 2 EXAMPLE "" "" "TEST_ARGS")
  add_executable(${name} ${source})
  target_link_libraries(${name} PRIVATE sbmpc sbmpc_examples_common sbmpc_warnings)
  target_compile_definitions(${name} PRIVATE SBMPC_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
                             SBMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  if(SBMPC_BUILD_TESTS)
    add_test(NAME example:${name} COMMAND ${name} ${EXAMPLE_TEST_ARGS})
  endif()
endfunction()

# Each CTest states the outcomes its run must reproduce (--expect KEY=VALUE,...,
# examples/common.hpp Expectations): a changed success count or status fails it.
sbmpc_add_example(01_table_4_3 01_table_4_3.cpp TEST_ARGS --count 5 --no-plot --expect successes=5 --delta-u 0.5,0.1)
sbmpc_add_example(02_openloop_fig_2_3_2_4 02_openloop_fig_2_3_2_4.cpp TEST_ARGS --no-plot)
sbmpc_add_example(05_sec_4_3_1_obstacles 05_sec_4_3_1_obstacles.cpp
                  TEST_ARGS --count 5 --no-plot --expect decoupled=5,full=5)
# Sec. 4.3.2: the 8 m hill stops both models; the 5 m hill: decoupled path, full
# none, the decoupled controls replayed on the full model hit the hill.
sbmpc_add_example(06_sec_4_3_2_steep_hill 06_sec_4_3_2_steep_hill.cpp
                  TEST_ARGS --max-expansions 20000 --no-plot
                  --expect text.decoupled=no_path,text.full=no_path,text.replay=none
                  --expect lower.decoupled=success,lower.full=no_path,lower.replay=hits_hill
                  --expect mirrored.decoupled=success,mirrored.full=no_path,mirrored.replay=hits_hill
                  --expect open.decoupled=success,open.full=no_path,open.replay=misses
                  --expect open-heading0.decoupled=no_path,open-heading0.full=no_path
                  --expect sweep.20.lower.full=no_path,sweep.40.lower.full=no_path,sweep.80.lower.full=no_path
                  --expect sweep.160.lower.full=no_path,sweep.40.open.full=success)
# Sec. 4.3.3: the kinematic model climbs the cliff, neither dynamic model does (also with B = 40, 80, aimed).
sbmpc_add_example(07_sec_4_3_3_cliff 07_sec_4_3_3_cliff.cpp
                  TEST_ARGS --max-expansions 60000 --no-plot --expect kinematic=success,decoupled=no_path,full=no_path
                  --expect 40.heading0.decoupled=no_path,40.heading0.full=no_path,40.aimed.decoupled=no_path
                  --expect 40.aimed.full=no_path,80.heading0.decoupled=no_path,80.heading0.full=no_path
                  --expect 80.aimed.decoupled=no_path,80.aimed.full=no_path)
# --quick: 20000 expansions per named case, so only the local-minima cup is solved.
sbmpc_add_example(03_sec_4_2_kinematic3d 03_sec_4_2_kinematic3d.cpp
                  TEST_ARGS --quick --scenarios 3 --no-plot
                  --expect steep-hill=limit_reached,steep-hill-terrain=limit_reached,cliff=limit_reached
                  --expect cliff-box=limit_reached,cliff-polygon=limit_reached,cliff-terrain=limit_reached
                  --expect local-minima=success,multiple=3)
sbmpc_add_example(04_sec_4_4_tuning 04_sec_4_4_tuning.cpp
                  TEST_ARGS --scenarios 2 --samples 20:30:10 --grids 0.1,0.5 --max-expansions 5000 --repeats 1 --no-plot
                  --expect single.samples.20=success,single.samples.30=success
                  --expect single.grids.0.1=success,single.grids.0.5=success
                  --expect family.samples.20=2,family.samples.30=2,family.grids.0.1=2,family.grids.0.5=1)
# A user's own model and checker (core only); exits 1 unless the plan succeeds, replays exactly and verifies.
sbmpc_add_example(08_custom_model 08_custom_model.cpp)
# Closed loop (issue 10): each prints its figures; the CTests pin the outcomes on a few scenarios.
sbmpc_add_example(11_loop_current 11_loop_current.cpp TEST_ARGS --count 6 --quick --no-plot
                  --expect robust.goal_clean=6,robust.collisions=0,openloop.goal_clean=0)
sbmpc_add_example(09_loop_unknown_obstacles 09_loop_unknown_obstacles.cpp TEST_ARGS --count 10 --no-plot
                  --expect loop.goal_clean=10,omniscient.success=10)
# Seeds 3011-3015 hold a snapshot collision (3011): prediction avoids it.
sbmpc_add_example(10_loop_moving_obstacle 10_loop_moving_obstacle.cpp TEST_ARGS --count 5 --seed 3011 --no-plot
                  --expect predicted.goal_clean=5,predicted.collisions=0,snapshot.collisions=1)
# Mismatch (decoupled plans, full plant): deterministic (expansion budgets); outcomes of the first two 4.3.1 files.
sbmpc_add_example(12_loop_nps 12_loop_nps.cpp TEST_ARGS --count 2 --no-plot
                  --expect same.goal_clean=2,full.goal_clean=1,current.goal_clean=1,perturbed.goal_clean=1
                  --expect margin.goal_clean=2,hill.stuck=yes)
