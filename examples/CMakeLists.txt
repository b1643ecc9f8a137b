function(sbmpc_add_example name)
  add_executable(${name} ${ARGN})
  target_link_libraries(${name} PRIVATE sbmpc sbmpc_warnings)
  target_compile_definitions(${name} PRIVATE SBMPC_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
                             SBMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
endfunction()
