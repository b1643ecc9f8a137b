# `sbmpc view` through the command line (tests/CMakeLists.txt, cli:view-*):
#   cmake -DSBMPC=<exe> -DDATA=<tests/data> -DWORK_DIR=<dir> -P view_cli.cmake
# A 2-D plan viewed over its scenario: exit 0 and a complete page (also on stdout with -o -);
# over a 3-D scenario: exit 2 naming the overlay file and `model`, and no page; an unwritable
# output: exit 2 naming -o, no file; an overlay that is not a result or run: exit 2 naming `format`.
cmake_minimum_required(VERSION 3.22)
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
set(open_water ${DATA}/cli/open_water.json)
set(scenario3d ${DATA}/scenarios/sec-4.2.4/000.json)

function(expect rc_want err_want)
  execute_process(COMMAND "${SBMPC}" ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "sbmpc ${ARGN}\n-- exit: ${rc}\n-- stderr: ${err}")
  if(NOT rc STREQUAL "${rc_want}")
    message(FATAL_ERROR "expected exit status ${rc_want}, got '${rc}'")
  endif()
  if(err_want)
    string(FIND "${err}" "${err_want}" pos)
    if(pos EQUAL -1)
      message(FATAL_ERROR "stderr does not contain '${err_want}'")
    endif()
  endif()
  set(out "${out}" PARENT_SCOPE)
endfunction()

expect(0 "" plan ${open_water} -o ${WORK_DIR}/r2d.json)
# Success: a complete page with the scene document.
expect(0 "" view ${open_water} ${WORK_DIR}/r2d.json -o ${WORK_DIR}/v.html)
file(READ ${WORK_DIR}/v.html page)
string(FIND "${page}" "<!DOCTYPE html>" head)
string(FIND "${page}" "id=\"sbmpc-scene\"" scene)
string(FIND "${page}" "</html>" tail)
if(NOT head EQUAL 0 OR scene EQUAL -1 OR tail EQUAL -1)
  message(FATAL_ERROR "v.html is not a complete view page")
endif()
expect(0 "" view ${open_water} -o -)
string(FIND "${out}" "id=\"sbmpc-scene\"" scene)
if(scene EQUAL -1)
  message(FATAL_ERROR "view -o - printed no page")
endif()
# A 2-D result over a 3-D scenario: rejected naming the file and the field, nothing written.
expect(2 "sbmpc: ${WORK_DIR}/r2d.json: model: the result is for model 'kinematic2d', the scenario's model is 'kinematic3d'"
       view ${scenario3d} ${WORK_DIR}/r2d.json -o ${WORK_DIR}/wrong.html)
if(EXISTS ${WORK_DIR}/wrong.html)
  message(FATAL_ERROR "a rejected view left ${WORK_DIR}/wrong.html")
endif()
# An unwritable output: exit 2 naming -o, no file.
expect(2 "sbmpc: -o: cannot write '${WORK_DIR}/no/such/dir/v.html'"
       view ${open_water} ${WORK_DIR}/r2d.json -o ${WORK_DIR}/no/such/dir/v.html)
if(EXISTS ${WORK_DIR}/no/such/dir/v.html)
  message(FATAL_ERROR "an unwritable output left a file")
endif()
# Not a result or run (a scenario), a missing overlay file, a broken one.
expect(2 "sbmpc: ${open_water}: format: expected \"sbmpc-result/1\" or \"sbmpc-run/1\", got 'sbmpc-scenario/1'"
       view ${open_water} ${open_water} -o ${WORK_DIR}/x.html)
expect(2 "sbmpc: ${WORK_DIR}/none.json: cannot open file" view ${open_water} ${WORK_DIR}/none.json -o ${WORK_DIR}/x.html)
file(WRITE ${WORK_DIR}/broken.json "{\"format\": \"sbmpc-result/1\", \"model\": \"kinematic2d\"")
expect(2 "sbmpc: ${WORK_DIR}/broken.json: model: invalid JSON" view ${open_water} ${WORK_DIR}/broken.json -o ${WORK_DIR}/x.html)
if(EXISTS ${WORK_DIR}/x.html)
  message(FATAL_ERROR "a rejected view left ${WORK_DIR}/x.html")
endif()
