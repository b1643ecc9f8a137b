find_package(Catch2 2 REQUIRED)
include(Catch)

add_library(sbmpc_catch_main OBJECT catch_main.cpp)
target_link_libraries(sbmpc_catch_main PUBLIC Catch2::Catch2)
# The same language level as the tests (Catch2 declares its std::string_view printer only from C++17;
# clang 14 defaults to C++14, GCC 12 to C++17).
target_compile_features(sbmpc_catch_main PUBLIC cxx_std_20)

# One executable per area so the areas compile in parallel.
# sbmpc_add_test(name [CORE] sources...): CORE tests need only the header-only core.
function(sbmpc_add_test name)
  set(lib sbmpc)
  set(sources ${ARGN})
  if(ARGV1 STREQUAL "CORE")
    set(lib sbmpc_core)
    list(REMOVE_AT sources 0)
  endif()
  add_executable(${name} ${sources})
  target_link_libraries(${name} PRIVATE ${lib} sbmpc_catch_main Catch2::Catch2 sbmpc_warnings)
  target_compile_definitions(${name} PRIVATE
    SBMPC_DATA_DIR="${CMAKE_SOURCE_DIR}/tests/data"
    SBMPC_SOURCE_DIR="${CMAKE_SOURCE_DIR}")
  catch_discover_tests(${name} TEST_PREFIX "${name}:")
endfunction()

sbmpc_add_test(test_core CORE test_halton.cpp test_heap.cpp test_grid.cpp test_pool.cpp test_search.cpp alloc_counter.cpp)
sbmpc_add_test(test_replay_exact CORE test_replay_exact.cpp)
sbmpc_add_test(test_models CORE test_kinematic2d.cpp test_sin_cos.cpp test_lanes.cpp)
# The lanes once more with their portable loops (what a target without SSE2 compiles).
sbmpc_add_test(test_lanes_portable CORE test_lanes.cpp)
target_compile_definitions(test_lanes_portable PRIVATE SBMPC_NO_SIMD)
sbmpc_add_test(test_collision test_collision.cpp)
sbmpc_add_test(test_path_query test_path_query.cpp)
# The world's lazy builds raced by threads, on its own for the tsan preset (label `concurrency`).
add_test(NAME concurrency:world-queries COMMAND test_collision "world: concurrent queries give the single-threaded answers")
set_tests_properties(concurrency:world-queries PROPERTIES LABELS concurrency)
sbmpc_add_test(test_distance CORE test_distance.cpp)
# The scenario / result I/O, one area per file (shared fixtures in io_test_util.hpp).
sbmpc_add_test(test_io test_scenario_parse.cpp test_scenario_write.cpp test_result_io.cpp test_run.cpp
               alloc_counter.cpp)

# test_io mutates JSON documents with nlohmann::json directly.
target_link_libraries(test_io PRIVATE nlohmann_json::nlohmann_json)
sbmpc_add_test(test_nps_auv2 CORE test_nps_auv2.cpp)
sbmpc_add_test(test_closed_loop test_closed_loop.cpp)
target_link_libraries(test_closed_loop PRIVATE nlohmann_json::nlohmann_json)

# ---- Python package tests (tests/python, label `python`) ----
if(TARGET sbmpc_python)
  add_subdirectory(python)
endif()

# ---- Command-line tests (exit codes of `sbmpc`, see tests/cli/*.cmake) ----
if(TARGET sbmpc_cli)
  set(SBMPC_CLI_DATA ${CMAKE_SOURCE_DIR}/tests/data)
  set(SBMPC_CLI_WORK ${CMAKE_CURRENT_BINARY_DIR}/cli_work)
  # sbmpc_cli_test(name EXIT code ARGS a|b|c [STDERR text] [JSON_FILE f CHECKS k=v|k=v] [STDOUT_JSON])
  function(sbmpc_cli_test name)
    cmake_parse_arguments(T "STDOUT_JSON" "EXIT;ARGS;STDERR;JSON_FILE;CHECKS" "" ${ARGN})
    set(defs -DSBMPC=$<TARGET_FILE:sbmpc_cli> "-DARGS=${T_ARGS}" -DEXPECT_EXIT=${T_EXIT}
             -DCLEAN_DIR=${SBMPC_CLI_WORK}/${name})
    if(DEFINED T_STDERR)
      list(APPEND defs "-DEXPECT_STDERR=${T_STDERR}")
    endif()
    if(DEFINED T_JSON_FILE)
      list(APPEND defs "-DJSON_FILE=${T_JSON_FILE}" "-DJSON_CHECKS=${T_CHECKS}")
    endif()
    if(T_STDOUT_JSON)
      list(APPEND defs -DJSON_STDOUT=ON)
    endif()
    add_test(NAME cli:${name} COMMAND ${CMAKE_COMMAND} ${defs} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/run_cli.cmake)
  endfunction()

  # Every malformed scenario is rejected with exit 2 and a message naming the field.
  set(SBMPC_MALFORMED
      "invalid_json|invalid JSON" "empty|invalid JSON" "not_an_object|expected an object"
      "nan|goal.radius: invalid JSON" "infinity|start.state[1]: not a finite number"
      "missing_goal|goal: required field missing" "missing_goal_radius|goal.radius: required field missing"
      "missing_model|model: required field missing" "wrong_type_state|start.state: expected"
      "wrong_type_branching|planner.branching: expected an integer"
      "wrong_length_state|start.state: expected an array of 3 numbers"
      "wrong_length_goal|goal.position: expected an array of 2 numbers"
      "wrong_length_bounds|input_bounds.max: expected an array of 2"
      "negative_radius|obstacles[0].radius: must be >= 0" "negative_goal_radius|goal.radius: must be >= 0"
      "negative_vehicle_radius|vehicle.radius: must be >= 0"
      "bounds_min_above_max|state_bounds.min[1]: greater than state_bounds.max[1]"
      "unknown_model|model: unknown model 'torpedo'" "unknown_obstacle_type|obstacles[1].type: unknown obstacle type"
      "unknown_integrator|planner.integrator: unknown integrator" "unknown_format|format: unsupported format"
      "zero_integration_step|planner.integration_step: must be > 0"
      "negative_control_period|planner.control_period: must be > 0" "zero_branching|planner.branching: must be >= 1"
      "period_not_multiple|planner.control_period: must be a whole multiple"
      "start_outside_bounds|start.state[0]: -6 is outside state_bounds"
      "start_in_obstacle|start.state: start position is inside obstacles[0]"
      "unbounded_input|input_bounds.max[0]: must be finite for planning"
      "heightmap_zero_cell|obstacles[0].cell: must be > 0"
      "heightmap_ragged_depths|obstacles[0].depths[1]: rows must all have the same length"
      "heightmap_2d_model|obstacles[2].type: heightmap needs a 3-D"
      "zero_grid|planner.grid_resolution: must be > 0"
      "zero_grid_per_coordinate|planner.grid_resolution: no coordinate is gridded"
      "goal_outside_bounds|goal.position: the goal region lies outside the state bounds"
      "model_parameters_unknown|model_parameters.foo: unknown parameter"
      "obstacle_extent_overflow|obstacles[0].radius: the obstacle's extent (with the vehicle radius) reaches beyond"
      "max_expansions_2pow63|planner.max_expansions: must be <= 9223372036854775807"
      "branching_huge|planner.branching: must be <= 10000, got 200000000"
      "expansion_too_big|planner.branching: branching x integration steps per control period must be <= 10000000"
      "grid_too_fine|planner.grid_resolution[0]: too fine for the state bounds")
  foreach(entry IN LISTS SBMPC_MALFORMED)
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 case)
    list(GET parts 1 text)
    sbmpc_cli_test(reject-${case} EXIT 2 ARGS "plan|${SBMPC_CLI_DATA}/malformed/${case}.json" STDERR "${text}")
  endforeach()
  # The malformed directory holds nothing untested.
  file(GLOB SBMPC_MALFORMED_FILES RELATIVE ${SBMPC_CLI_DATA}/malformed ${SBMPC_CLI_DATA}/malformed/*.json)
  list(LENGTH SBMPC_MALFORMED_FILES n_files)
  list(LENGTH SBMPC_MALFORMED n_cases)
  if(NOT n_files EQUAL n_cases)
    message(WARNING "tests/data/malformed has ${n_files} scenarios but ${n_cases} cli:reject-* tests")
  endif()

  # Closed-loop members: rejected by `sbmpc run` (and by every command: the parser checks them) naming the field.
  set(SBMPC_MALFORMED_LOOP
      "plant_layout|plant.model: 'nps_auv2_full' does not share the state and input layout"
      "unknown_plant|plant.model: unknown model 'torpedo'"
      "velocity_length|obstacles[0].velocity: expected an array of 2 numbers"
      "sensing_negative|sensing.range: must be >= 0" "perturb_kinematic|plant.perturbation: the plant kinematic2d"
      "missing_max_time|loop.max_time: required field missing" "clearance_negative|loop.clearance: must be >= 0"
      "gradient_shape|current.gradient: expected an array of 2 rows" "hidden_not_bool|obstacles[1].hidden: expected true or false")
  foreach(entry IN LISTS SBMPC_MALFORMED_LOOP)
    string(REPLACE "|" ";" parts "${entry}")
    list(GET parts 0 case)
    list(GET parts 1 text)
    sbmpc_cli_test(reject-loop-${case} EXIT 2 ARGS "run|${SBMPC_CLI_DATA}/malformed/loop/${case}.json" STDERR "${text}")
  endforeach()
  # Runs: 0 at the goal, 1 for any other end with the run file still written.
  sbmpc_cli_test(run-goal EXIT 0
                 ARGS "run|${SBMPC_CLI_DATA}/scenarios/loop-2d/000.json|-o|${SBMPC_CLI_WORK}/run-goal/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/run-goal/r.json
                 CHECKS "format=sbmpc-run/1|status=goal_reached|model=kinematic2d|plant=kinematic2d|scenario=loop-2d/000")
  sbmpc_cli_test(run-timeout EXIT 1 ARGS "run|${SBMPC_CLI_DATA}/cli/loop_timeout.json|-o|${SBMPC_CLI_WORK}/run-timeout/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/run-timeout/r.json CHECKS "format=sbmpc-run/1|status=timeout")
  sbmpc_cli_test(run-stdout EXIT 0 ARGS "run|${SBMPC_CLI_DATA}/scenarios/loop-2d/001.json" STDERR "goal_reached")

  # The viewer: `sbmpc view SCENARIO [RESULT_OR_RUN ...] -o VIEW.html` (exit 0 / 2, no partial file).
  sbmpc_cli_test(view-no-output EXIT 2 ARGS "view|${SBMPC_CLI_DATA}/cli/open_water.json" STDERR "--output is required")
  sbmpc_cli_test(view-missing-scenario EXIT 2 ARGS "view|${SBMPC_CLI_WORK}/no-such-file.json|-o|${SBMPC_CLI_WORK}/v.html"
                 STDERR "cannot open file")
  sbmpc_cli_test(view-malformed-scenario EXIT 2
                 ARGS "view|${SBMPC_CLI_DATA}/malformed/negative_radius.json|-o|${SBMPC_CLI_WORK}/v.html"
                 STDERR "negative_radius.json: obstacles[0].radius: must be >= 0")
  add_test(NAME cli:view-overlays
           COMMAND ${CMAKE_COMMAND} -DSBMPC=$<TARGET_FILE:sbmpc_cli> -DDATA=${SBMPC_CLI_DATA}
                   -DWORK_DIR=${SBMPC_CLI_WORK}/view-overlays -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/view_cli.cmake)
  # The page in a browser (headless Chromium, SwiftShader WebGL): no JavaScript error, the scene and
  # the first path drawn (tests/browser/view_browser.py); skipped (77) without Chromium. Label
  # `browser`: the Release and dev presets run it, asan and clang skip it (CI time).
  find_program(SBMPC_BROWSER_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  if(SBMPC_BROWSER_PYTHON3)
    add_test(NAME browser:view-sec-4.2.4
             COMMAND ${SBMPC_BROWSER_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_browser.py
                     --sbmpc $<TARGET_FILE:sbmpc_cli> --mode plan --scenario ${SBMPC_CLI_DATA}/scenarios/sec-4.2.4/000.json
                     --work ${SBMPC_CLI_WORK}/browser-sec-4.2.4)
    add_test(NAME browser:view-loop-2d
             COMMAND ${SBMPC_BROWSER_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/browser/view_browser.py
                     --sbmpc $<TARGET_FILE:sbmpc_cli> --mode run --scenario ${SBMPC_CLI_DATA}/scenarios/loop-2d/000.json
                     --time 9.75 --work ${SBMPC_CLI_WORK}/browser-loop-2d)
    set_tests_properties(browser:view-sec-4.2.4 browser:view-loop-2d
                         PROPERTIES LABELS browser SKIP_RETURN_CODE 77 TIMEOUT 180)
  endif()

  # Bad command lines and missing files: exit 2.
  sbmpc_cli_test(args-none EXIT 2 ARGS "")
  sbmpc_cli_test(args-unknown-subcommand EXIT 2 ARGS "frobnicate")
  sbmpc_cli_test(args-plan-no-scenario EXIT 2 ARGS "plan" STDERR "scenario")
  sbmpc_cli_test(args-plan-unknown-option EXIT 2 ARGS "plan|${SBMPC_CLI_DATA}/cli/open_water.json|--frobnicate")
  sbmpc_cli_test(args-plan-missing-file EXIT 2 ARGS "plan|${SBMPC_CLI_WORK}/no-such-file.json" STDERR "cannot open file")
  sbmpc_cli_test(args-plan-unwritable-output EXIT 2
                 ARGS "plan|${SBMPC_CLI_DATA}/cli/open_water.json|-o|${SBMPC_CLI_WORK}/no/such/dir/r.json" STDERR "-o")
  sbmpc_cli_test(args-batch-no-out EXIT 2 ARGS "batch|${SBMPC_CLI_DATA}/cli/open_water.json" STDERR "--out")
  sbmpc_cli_test(args-batch-no-files EXIT 2 ARGS "batch|--out|${SBMPC_CLI_WORK}/args-batch-no-files")
  sbmpc_cli_test(args-batch-zero-jobs EXIT 2
                 ARGS "batch|${SBMPC_CLI_DATA}/cli/open_water.json|--out|${SBMPC_CLI_WORK}/x|--jobs|0" STDERR "--jobs")
  sbmpc_cli_test(args-batch-bad-jobs EXIT 2
                 ARGS "batch|${SBMPC_CLI_DATA}/cli/open_water.json|--out|${SBMPC_CLI_WORK}/x|--jobs|many" STDERR "--jobs")
  sbmpc_cli_test(args-simulate-no-controls EXIT 2 ARGS "simulate|${SBMPC_CLI_DATA}/cli/open_water.json"
                 STDERR "--controls")
  sbmpc_cli_test(args-simulate-missing-controls EXIT 2
                 ARGS "simulate|${SBMPC_CLI_DATA}/cli/open_water.json|--controls|${SBMPC_CLI_WORK}/none.json"
                 STDERR "cannot open file")
  sbmpc_cli_test(args-simulate-malformed-scenario EXIT 2
                 ARGS "simulate|${SBMPC_CLI_DATA}/malformed/negative_radius.json|--controls|${SBMPC_CLI_DATA}/malformed/controls/bad_duration.json"
                 STDERR "obstacles[0].radius")
  sbmpc_cli_test(help EXIT 0 ARGS "--help")
  foreach(case wrong_input_length missing_integrator bad_duration)
    set(text_wrong_input_length "controls[1].input: expected an array of 2 numbers")
    set(text_missing_integrator "integrator: required field missing")
    set(text_bad_duration "controls[0].duration: must be a whole multiple")
    sbmpc_cli_test(reject-controls-${case} EXIT 2
                   ARGS "simulate|${SBMPC_CLI_DATA}/cli/open_water.json|--controls|${SBMPC_CLI_DATA}/malformed/controls/${case}.json"
                   STDERR "${text_${case}}")
  endforeach()

  # Unknown fields (issue 11): a warning naming the field's path and the nearest known name,
  # exit status unchanged; --strict (before or after the subcommand) makes it an error, exit 2.
  # The closed-loop members (current, sensing, plant, loop, obstacles' hidden and velocity) are known.
  set(H ${SBMPC_CLI_DATA}/cli/hardening)
  sbmpc_cli_test(warn-misspelt-planner EXIT 0 ARGS "plan|${H}/misspelt.json|-o|${SBMPC_CLI_WORK}/warn-misspelt-planner/r.json"
                 STDERR "warning: planner.brancing: unknown field, ignored (did you mean `branching`?)")
  sbmpc_cli_test(warn-misspelt-obstacles EXIT 0 ARGS "plan|${H}/misspelt.json|-o|${SBMPC_CLI_WORK}/warn-misspelt-obstacles/r.json"
                 STDERR "warning: obstcles: unknown field, ignored (did you mean `obstacles`?)")
  sbmpc_cli_test(strict-plan EXIT 2 ARGS "--strict|plan|${H}/misspelt.json|-o|${SBMPC_CLI_WORK}/strict-plan/r.json"
                 STDERR "misspelt.json: obstcles: unknown field (did you mean `obstacles`?)")
  sbmpc_cli_test(strict-after-subcommand EXIT 2 ARGS "plan|${H}/misspelt.json|--strict"
                 STDERR "unknown field (did you mean")
  sbmpc_cli_test(strict-closed-loop-fields-known EXIT 0
                 ARGS "plan|--strict|${H}/closed_loop_fields.json|-o|${SBMPC_CLI_WORK}/strict-closed-loop-fields-known/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/strict-closed-loop-fields-known/r.json CHECKS "status=success")
  sbmpc_cli_test(strict-batch EXIT 2
                 ARGS "batch|--strict|${H}/misspelt.json|${SBMPC_CLI_DATA}/cli/open_water.json|--out|${SBMPC_CLI_WORK}/strict-batch|--jobs|1"
                 STDERR "misspelt.json: obstcles: unknown field"
                 JSON_FILE ${SBMPC_CLI_WORK}/strict-batch/open_water.json CHECKS "status=success")
  sbmpc_cli_test(warn-batch EXIT 0
                 ARGS "batch|${H}/misspelt.json|--out|${SBMPC_CLI_WORK}/warn-batch"
                 STDERR "warning: planner.brancing: unknown field, ignored (did you mean `branching`?)")
  sbmpc_cli_test(warn-simulate-controls EXIT 0
                 ARGS "simulate|${SBMPC_CLI_DATA}/cli/open_water.json|--controls|${H}/controls_misspelt.json|-o|${SBMPC_CLI_WORK}/warn-simulate-controls/s.json"
                 STDERR "warning: controls[0].inptu: unknown field, ignored (did you mean `input`?)")
  sbmpc_cli_test(strict-simulate-controls EXIT 2
                 ARGS "simulate|--strict|${SBMPC_CLI_DATA}/cli/open_water.json|--controls|${H}/controls_misspelt.json"
                 STDERR "integration_stp: unknown field (did you mean `integration_step`?)")
  sbmpc_cli_test(strict-simulate-scenario EXIT 2
                 ARGS "simulate|--strict|${H}/misspelt.json|--controls|${SBMPC_CLI_DATA}/cli/controls_input_violation.json"
                 STDERR "unknown field (did you mean")
  # The graph's memory budget (planner.max_graph_bytes) ends a search with limit_reached.
  sbmpc_cli_test(plan-memory-budget EXIT 1 ARGS "plan|${H}/memory_budget.json|-o|${SBMPC_CLI_WORK}/plan-memory-budget/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/plan-memory-budget/r.json CHECKS "status=limit_reached")

  # Planning outcomes: 0 success, 1 no_path / limit_reached with the result still written.
  sbmpc_cli_test(plan-success EXIT 0 ARGS "plan|${SBMPC_CLI_DATA}/cli/open_water.json|-o|${SBMPC_CLI_WORK}/plan-success/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/plan-success/r.json CHECKS "status=success|model=kinematic2d|scenario=cli/open-water")
  sbmpc_cli_test(plan-stdout EXIT 0 ARGS "plan|${SBMPC_CLI_DATA}/cli/open_water.json" STDOUT_JSON)
  sbmpc_cli_test(plan-no-path EXIT 1 ARGS "plan|${SBMPC_CLI_DATA}/cli/no_path.json|-o|${SBMPC_CLI_WORK}/plan-no-path/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/plan-no-path/r.json CHECKS "status=no_path")
  sbmpc_cli_test(plan-limit EXIT 1 ARGS "plan|${SBMPC_CLI_DATA}/cli/limit.json|-o|${SBMPC_CLI_WORK}/plan-limit/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/plan-limit/r.json CHECKS "status=limit_reached")
  sbmpc_cli_test(plan-table-4.3 EXIT 0
                 ARGS "plan|${SBMPC_CLI_DATA}/cli/table-4.3-000.json|-o|${SBMPC_CLI_WORK}/plan-table-4.3/r.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/plan-table-4.3/r.json CHECKS "status=success|integrator=euler")

  # Terrain (heightmap obstacles) through the command line: the example's steep hill
  # and cliff terrain cases as scenario files (tests/data/scenarios/terrain), each planned
  # to success (about 2.7 s and 1.3 s in Release; budgets in expansions, no time limit).
  foreach(s steep_hill_terrain cliff_terrain)
    sbmpc_cli_test(plan-terrain-${s} EXIT 0
                   ARGS "plan|${SBMPC_CLI_DATA}/scenarios/terrain/${s}.json|-o|${SBMPC_CLI_WORK}/plan-terrain-${s}/r.json"
                   JSON_FILE ${SBMPC_CLI_WORK}/plan-terrain-${s}/r.json CHECKS "status=success|model=kinematic3d")
  endforeach()

  # A plan's own result replays with no violation into the goal.
  foreach(s cli/open_water cli/table-4.3-000)
    string(REPLACE "/" "-" tag "${s}")
    add_test(NAME cli:replay-${tag}
             COMMAND ${CMAKE_COMMAND} -DSBMPC=$<TARGET_FILE:sbmpc_cli> -DSCENARIO=${SBMPC_CLI_DATA}/${s}.json
                     -DWORK_DIR=${SBMPC_CLI_WORK}/replay-${tag} -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/plan_and_replay.cmake)
  endforeach()
  # Every public family planned by `sbmpc batch` gives the recorded results (re-recorded only for an
  # intended change of arithmetic, e.g. the models' own sin_cos; the commit says so)
  # (statuses, costs, expansions, nodes, controls and trajectory; tests/cli/result_digest.py).
  find_program(SBMPC_PYTHON3 NAMES python3 PATHS /usr/bin NO_DEFAULT_PATH)
  find_program(SBMPC_PYTHON3 NAMES python3)
  if(SBMPC_PYTHON3)
    add_test(NAME cli:same-results
             COMMAND ${CMAKE_COMMAND} -DSBMPC=$<TARGET_FILE:sbmpc_cli> -DPYTHON=${SBMPC_PYTHON3}
                     -DDATA_DIR=${SBMPC_CLI_DATA} -DWORK_DIR=${SBMPC_CLI_WORK}/same-results
                     -DREFERENCE=${SBMPC_CLI_DATA}/reference/plan_results.json
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/cli/same_results.cmake)
    # Label `slow`: the asan test preset skips it (CI time; Release and clang run it).
    set_tests_properties(cli:same-results PROPERTIES TIMEOUT 1800 LABELS slow)
  endif()
  # Simulate exits 0 when it ran, also when the controls break a constraint.
  sbmpc_cli_test(simulate-violation EXIT 0
                 ARGS "simulate|${SBMPC_CLI_DATA}/cli/open_water.json|--controls|${SBMPC_CLI_DATA}/cli/controls_input_violation.json|-o|${SBMPC_CLI_WORK}/simulate-violation/s.json"
                 JSON_FILE ${SBMPC_CLI_WORK}/simulate-violation/s.json
                 CHECKS "status=simulated|violation.kind=input_bounds|violation.t=1.0|goal_reached=OFF")

  # Batch: 0 all success, 1 some not success, 2 any rejected (the others still written).
  sbmpc_cli_test(batch-all-success EXIT 0
                 ARGS "batch|${SBMPC_CLI_DATA}/cli/open_water.json|${SBMPC_CLI_DATA}/cli/table-4.3-000.json|--out|${SBMPC_CLI_WORK}/batch-all-success|--jobs|2"
                 JSON_FILE ${SBMPC_CLI_WORK}/batch-all-success/table-4.3-000.json CHECKS "status=success")
  sbmpc_cli_test(batch-some-fail EXIT 1
                 ARGS "batch|${SBMPC_CLI_DATA}/cli/open_water.json|${SBMPC_CLI_DATA}/cli/limit.json|--out|${SBMPC_CLI_WORK}/batch-some-fail"
                 JSON_FILE ${SBMPC_CLI_WORK}/batch-some-fail/limit.json CHECKS "status=limit_reached")
  sbmpc_cli_test(batch-rejected EXIT 2
                 ARGS "batch|${SBMPC_CLI_DATA}/malformed/negative_radius.json|${SBMPC_CLI_DATA}/cli/open_water.json|${SBMPC_CLI_WORK}/batch-rejected/missing.json|--out|${SBMPC_CLI_WORK}/batch-rejected|--jobs|1"
                 STDERR "obstacles[0].radius: must be >= 0"
                 JSON_FILE ${SBMPC_CLI_WORK}/batch-rejected/open_water.json CHECKS "status=success")
  sbmpc_cli_test(batch-same-stems EXIT 0
                 ARGS "batch|${SBMPC_CLI_DATA}/cli/open_water.json|${SBMPC_CLI_DATA}/cli/same-stem/open_water.json|--out|${SBMPC_CLI_WORK}/batch-same-stems"
                 JSON_FILE ${SBMPC_CLI_WORK}/batch-same-stems/same-stem_open_water.json
                 CHECKS "status=success|scenario=cli/same-stem/open-water")

  # Determinism and faults under threads (issue 11). Label `concurrency`: what the tsan
  # preset builds and runs (with the batch tests above and the concurrent world queries).
  if(SBMPC_PYTHON3)
    # plan twice and batch --jobs 1/2/3 give byte-identical results apart from timing fields.
    set(SBMPC_DETERMINISM_SCENARIOS cli/open_water cli/limit cli/no_path cli/table-4.3-000
        scenarios/table-4.3/001 scenarios/table-4.3/002 scenarios/table-4.3/003 scenarios/table-4.4/000
        scenarios/table-4.4/001 scenarios/sec-4.2.4/000 scenarios/sec-4.3.1-decoupled/000
        scenarios/sec-4.3.1-full/000)
    list(TRANSFORM SBMPC_DETERMINISM_SCENARIOS PREPEND ${SBMPC_CLI_DATA}/)
    list(TRANSFORM SBMPC_DETERMINISM_SCENARIOS APPEND .json)
    add_test(NAME cli:determinism
             COMMAND ${SBMPC_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/determinism.py $<TARGET_FILE:sbmpc_cli>
                     ${SBMPC_CLI_WORK}/determinism ${SBMPC_DETERMINISM_SCENARIOS})
    # A batch of many files interrupted by SIGINT / SIGTERM: exit 130 / 143, only complete
    # results, no temp files, the finished files named on stderr, the rejected file counted.
    foreach(sig SIGINT SIGTERM)
      add_test(NAME cli:batch-interrupt-${sig}
               COMMAND ${SBMPC_PYTHON3} ${CMAKE_CURRENT_SOURCE_DIR}/cli/batch_interrupt.py $<TARGET_FILE:sbmpc_cli>
                       ${SBMPC_CLI_DATA}/scenarios/table-4.4/000.json ${SBMPC_CLI_DATA}/malformed/negative_radius.json
                       ${SBMPC_CLI_WORK}/batch-interrupt-${sig} 200 2 ${sig})
    endforeach()
    set_tests_properties(cli:determinism cli:batch-interrupt-SIGINT cli:batch-interrupt-SIGTERM
                         PROPERTIES LABELS concurrency)
  endif()
  set_tests_properties(cli:batch-all-success cli:batch-some-fail cli:batch-rejected cli:batch-same-stems
                       PROPERTIES LABELS concurrency)
endif()
sbmpc_add_test(test_kinematic3d CORE test_kinematic3d.cpp)

# The installed package works for a downstream project: find_package(sbmpc CONFIG REQUIRED)
# (sbmpc::sbmpc), and COMPONENTS core (sbmpc::core) with FCL unfindable (tests/consumer/run.cmake).
add_test(NAME package:consumer
         COMMAND ${CMAKE_COMMAND} -DBUILD_DIR=${CMAKE_BINARY_DIR} -DSOURCE_DIR=${CMAKE_SOURCE_DIR}
                 -DWORK_DIR=${CMAKE_BINARY_DIR}/consumer-test -DBUILD_TYPE=${CMAKE_BUILD_TYPE}
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}" "-DLINK_FLAGS=${CMAKE_EXE_LINKER_FLAGS}"
                 -P ${CMAKE_SOURCE_DIR}/tests/consumer/run.cmake)
set_tests_properties(package:consumer PROPERTIES TIMEOUT 600)

if(TARGET sbmpc_cli)
  sbmpc_add_test(test_cli_replay test_cli_replay.cpp)
  target_link_libraries(test_cli_replay PRIVATE nlohmann_json::nlohmann_json)
  target_compile_definitions(test_cli_replay PRIVATE SBMPC_CLI="$<TARGET_FILE:sbmpc_cli>")
  add_dependencies(test_cli_replay sbmpc_cli)
endif()
sbmpc_add_test(test_nps_planning test_nps_planning.cpp)
sbmpc_add_test(test_heightmap test_heightmap.cpp alloc_counter.cpp)
sbmpc_add_test(test_sec_4_2 test_sec_4_2.cpp)
sbmpc_add_test(test_model_contract CORE test_model_contract.cpp)

# Fuzz entry functions: corpus replay in every build, libFuzzer targets with clang (tests/fuzz).
add_subdirectory(fuzz)
# Issue 11 (hardening): one test per row of its table, the limits, unknown-field warnings.
sbmpc_add_test(test_hardening test_hardening.cpp)
target_link_libraries(test_hardening PRIVATE nlohmann_json::nlohmann_json)
# Randomized verification at scale: SBMPC_RANDOM_PROBLEMS=10000 for the long mode.
sbmpc_add_test(test_random_verify test_random_verify.cpp)
if(CMAKE_CXX_FLAGS MATCHES "sanitize")
  target_compile_definitions(test_random_verify PRIVATE SBMPC_RANDOM_DEFAULT_COUNT=100)
else()
  target_compile_definitions(test_random_verify PRIVATE SBMPC_RANDOM_DEFAULT_COUNT=800)
endif()

# The viewer (`sbmpc view`, sbmpc/io/view.hpp): the scene document in the page against the
# files read independently, overlay rejections, atomic writes. Runs in every build (no browser).
sbmpc_add_test(test_view test_view.cpp)
target_link_libraries(test_view PRIVATE nlohmann_json::nlohmann_json)
