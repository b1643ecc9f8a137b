# Plans every public scenario family with `sbmpc batch` into a clean directory and
# compares the results with the recorded reference (tests/cli/result_digest.py
# check: status, cost, path_length, expansions, nodes and a digest of controls and
# trajectory, per file). Fails on any difference, a missing result, or a batch that
# rejected a file. The scenarios are planned from copies with `planner.time_limit`
# 0 (budgets in expansions only) and `planner.max_refinements` 0 (the dissertation's search,
# which the reference recorded; a refining search differs only where it answered no_path): the reference holds no limit_reached result, so
# no reference search ended on the clock, and a loaded machine must not end one
# (table-4.4/021 needs about 1e5 expansions, near the default 10 s when the cores are busy).
#   cmake -DSBMPC=<exe> -DPYTHON=<python3> -DDATA_DIR=tests/data -DWORK_DIR=dir
#         [-DREFERENCE=plan_results.json] [-DFAMILIES=a;b] -P same_results.cmake
cmake_minimum_required(VERSION 3.22)
if(NOT DEFINED REFERENCE)
  set(REFERENCE "${DATA_DIR}/reference/plan_results.json")
endif()
if(NOT DEFINED FAMILIES)
  set(FAMILIES table-4.3 table-4.4 sec-4.2.4 sec-4.3.1-decoupled sec-4.3.1-full terrain)
endif()
get_filename_component(digest "${CMAKE_CURRENT_LIST_DIR}/result_digest.py" ABSOLUTE)
file(REMOVE_RECURSE "${WORK_DIR}")
set(dirs "")
foreach(family IN LISTS FAMILIES)
  set(out "${WORK_DIR}/${family}")  # result_digest.py keys results by this directory's name
  file(MAKE_DIRECTORY "${out}")
  set(in "${WORK_DIR}/scenarios/${family}")
  file(MAKE_DIRECTORY "${in}")
  file(GLOB originals "${DATA_DIR}/scenarios/${family}/*.json")
  # Copies with the wall-clock limit off; Python's json keeps every double exactly (repr).
  execute_process(COMMAND "${PYTHON}" -c [=[
import json, pathlib, sys
out = pathlib.Path(sys.argv[1])
for f in sys.argv[2:]:
    d = json.loads(pathlib.Path(f).read_text())
    d.setdefault("planner", {})["time_limit"] = 0
    d["planner"]["max_refinements"] = 0  # the reference is the dissertation's search (no refinement)
    (out / pathlib.Path(f).name).write_text(json.dumps(d))
]=] "${in}" ${originals} RESULT_VARIABLE rc ERROR_VARIABLE err)
  if(NOT rc STREQUAL "0")
    message(FATAL_ERROR "copying the ${family} scenarios failed:\n${err}")
  endif()
  file(GLOB files "${in}/*.json")
  list(LENGTH files n)
  if(n EQUAL 0)
    message(FATAL_ERROR "no scenario files in ${DATA_DIR}/scenarios/${family}")
  endif()
  execute_process(COMMAND "${SBMPC}" -q batch ${files} --out "${out}" RESULT_VARIABLE rc OUTPUT_VARIABLE summary
                  ERROR_VARIABLE err)
  message(STATUS "${family}: ${n} files, batch exit ${rc}\n${summary}")
  # 0: all success, 1: some no_path / limit_reached (compared below); 2: rejected or not written.
  if(NOT rc STREQUAL "0" AND NOT rc STREQUAL "1")
    message(FATAL_ERROR "sbmpc batch on ${family} exited '${rc}':\n${err}")
  endif()
  list(APPEND dirs "${out}")
endforeach()
execute_process(COMMAND "${PYTHON}" "${digest}" check "${REFERENCE}" ${dirs} RESULT_VARIABLE rc OUTPUT_VARIABLE report
                ERROR_VARIABLE err)
message(STATUS "${report}")
if(NOT rc STREQUAL "0")
  message(FATAL_ERROR "results differ from ${REFERENCE} (exit '${rc}'):\n${report}${err}")
endif()
