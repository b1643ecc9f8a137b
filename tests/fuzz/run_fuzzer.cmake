# CTest `fuzz:<target>`: run a libFuzzer binary for a fixed budget on top of the
# regression corpus, from a fresh scratch corpus directory (so the repository is
# never written), and fail on any finding (crash, leak, timeout, out-of-memory).
# -D FUZZER, SECONDS, WORK_DIR, DICT, CORPUS (a list of files and directories).
file(REMOVE_RECURSE ${WORK_DIR})
file(MAKE_DIRECTORY ${WORK_DIR}/corpus ${WORK_DIR}/artifacts)
set(seeds)
foreach(c IN LISTS CORPUS)
  if(IS_DIRECTORY ${c})
    list(APPEND seeds ${c})
  else()
    # libFuzzer takes directories only: single seed files are copied to the scratch corpus.
    # (under a unique name: several seeds are called 000.json).
    string(MD5 tag "${c}")
    get_filename_component(name "${c}" NAME)
    file(COPY_FILE ${c} ${WORK_DIR}/corpus/${tag}-${name})
  endif()
endforeach()
execute_process(
  COMMAND ${FUZZER} -max_total_time=${SECONDS} -timeout=5 -rss_limit_mb=2048 -max_len=16384
          -dict=${DICT} -print_final_stats=1 -artifact_prefix=${WORK_DIR}/artifacts/
          ${WORK_DIR}/corpus ${seeds}
  RESULT_VARIABLE rc
  OUTPUT_VARIABLE out ERROR_VARIABLE out)
string(REGEX MATCH "stat::number_of_executed_units: *[0-9]+" execs "${out}")
message(STATUS "${FUZZER}: ${execs}")
if(NOT rc EQUAL 0)
  file(GLOB artifacts ${WORK_DIR}/artifacts/*)
  message(FATAL_ERROR "${out}\n${FUZZER} failed (exit ${rc}); artifacts: ${artifacts}\n"
                      "Fix the bug and add the artifact to tests/data/fuzz/<target>/ (README, \"Fuzzing\").")
endif()
