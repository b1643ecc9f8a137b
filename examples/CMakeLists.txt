function(sbmpc_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sbmpc sbmpc_warnings)
  target_compile_definitions(${name} PRIVATE SBMPC_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
                             SBMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()

sbmpc_add_example(01_table_4_3 01_table_4_3.cpp)
if(SBMPC_BUILD_TESTS)
  add_test(NAME example:01_table_4_3 COMMAND 01_table_4_3 --count 5 --no-plot)
endif()

sbmpc_add_example(02_openloop_fig_2_3_2_4 02_openloop_fig_2_3_2_4.cpp)
if(SBMPC_BUILD_TESTS)
  add_test(NAME example:02_openloop_fig_2_3_2_4 COMMAND 02_openloop_fig_2_3_2_4 --no-plot)
endif()

sbmpc_add_example(05_sec_4_3_1_obstacles 05_sec_4_3_1_obstacles.cpp)
if(SBMPC_BUILD_TESTS)
  add_test(NAME example:05_sec_4_3_1_obstacles COMMAND 05_sec_4_3_1_obstacles --count 5 --no-plot)
endif()

sbmpc_add_example(06_sec_4_3_2_steep_hill 06_sec_4_3_2_steep_hill.cpp)
if(SBMPC_BUILD_TESTS)
  add_test(NAME example:06_sec_4_3_2_steep_hill COMMAND 06_sec_4_3_2_steep_hill --max-expansions 20000 --no-plot)
endif()

sbmpc_add_example(07_sec_4_3_3_cliff 07_sec_4_3_3_cliff.cpp)
if(SBMPC_BUILD_TESTS)
  add_test(NAME example:07_sec_4_3_3_cliff COMMAND 07_sec_4_3_3_cliff --max-expansions 60000 --no-plot)
endif()

sbmpc_add_example(03_sec_4_2_kinematic3d 03_sec_4_2_kinematic3d.cpp)
if(SBMPC_BUILD_TESTS)
  add_test(NAME example:03_sec_4_2_kinematic3d COMMAND 03_sec_4_2_kinematic3d --quick --scenarios 3 --no-plot)
endif()

sbmpc_add_example(04_sec_4_4_tuning 04_sec_4_4_tuning.cpp)
if(SBMPC_BUILD_TESTS)
  add_test(NAME example:04_sec_4_4_tuning
           COMMAND 04_sec_4_4_tuning --scenarios 2 --samples 20:30:10 --grids 0.1,0.5 --max-expansions 5000
                   --repeats 1 --no-plot)
endif()
