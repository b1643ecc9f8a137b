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
