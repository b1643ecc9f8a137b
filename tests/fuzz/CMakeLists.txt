# Fuzzing (issue 11). Two entry functions, each `LLVMFuzzerTestOneInput`:
#   fuzz_scenario.cpp  sbmpc::io::parse_scenario (the scenario text entry point)
#   fuzz_controls.cpp  sbmpc::io::parse_controls / parse_result (`sbmpc simulate --controls`)
# In every build, fuzz_replay_<target> (replay_main.cpp, no libFuzzer) feeds the
# regression corpus tests/data/fuzz/<target>/ (seeds and every finding) and the
# repository's sample files to the entry function: CTest `fuzz-replay:<target>`.
# With clang and SBMPC_BUILD_FUZZERS=ON, fuzz_<target> is the libFuzzer binary
# (-fsanitize=fuzzer,address,undefined over an instrumented copy of the library)
# and CTest `fuzz:<target>` runs it for a short fixed budget on top of the corpus
# (label `fuzz`). A long campaign: README, "Fuzzing".
set(SBMPC_FUZZ_TARGETS scenario controls)
set(SBMPC_FUZZ_DATA ${CMAKE_SOURCE_DIR}/tests/data)
# What each target replays besides tests/data/fuzz/<target>/ (every public scenario: the
# scenario target also checks that each one round-trips through scenario_to_json) ...
set(SBMPC_FUZZ_REPLAY_scenario ${SBMPC_FUZZ_DATA}/malformed ${SBMPC_FUZZ_DATA}/cli ${SBMPC_FUZZ_DATA}/scenarios)
set(SBMPC_FUZZ_REPLAY_controls ${SBMPC_FUZZ_DATA}/malformed/controls ${SBMPC_FUZZ_DATA}/cli/controls_input_violation.json)
# ... and what its short CTest run starts from (one scenario per family: loading all 502
# instrumented takes a good part of the budget; the long campaign takes them all).
set(SBMPC_FUZZ_SEEDS_scenario ${SBMPC_FUZZ_DATA}/malformed ${SBMPC_FUZZ_DATA}/cli)
foreach(family table-4.3 table-4.4 sec-4.2.4 sec-4.3.1-decoupled sec-4.3.1-full)
  list(APPEND SBMPC_FUZZ_SEEDS_scenario ${SBMPC_FUZZ_DATA}/scenarios/${family}/000.json)
endforeach()
set(SBMPC_FUZZ_SEEDS_controls ${SBMPC_FUZZ_REPLAY_controls})

foreach(t IN LISTS SBMPC_FUZZ_TARGETS)
  add_executable(fuzz_replay_${t} fuzz_${t}.cpp replay_main.cpp)
  target_link_libraries(fuzz_replay_${t} PRIVATE sbmpc sbmpc_warnings)
  add_test(NAME fuzz-replay:${t}
           COMMAND fuzz_replay_${t} ${SBMPC_FUZZ_DATA}/fuzz/${t} ${SBMPC_FUZZ_REPLAY_${t}})
endforeach()

if(NOT SBMPC_BUILD_FUZZERS)
  return()
endif()
if(NOT CMAKE_CXX_COMPILER_ID STREQUAL "Clang")
  message(STATUS "SBMPC_BUILD_FUZZERS needs clang (libFuzzer); the fuzz targets are not built with "
                 "${CMAKE_CXX_COMPILER_ID}")
  return()
endif()

# The library again, instrumented for coverage and checked by ASan + UBSan (the
# regular `sbmpc` target of this build stays uninstrumented). Assertions on.
# SBMPC_FUZZ_SANITIZERS=undefined gives a faster binary for long campaigns (about twice the
# executions per second; library assertions and libstdc++'s bounds checks stand in for ASan).
set(SBMPC_FUZZ_SANITIZERS "address,undefined" CACHE STRING "Sanitizers of the fuzz targets besides fuzzer")
set(SBMPC_FUZZ_FLAGS -fsanitize=${SBMPC_FUZZ_SANITIZERS} -fno-sanitize-recover=undefined -fno-omit-frame-pointer -g
    -UNDEBUG -D_GLIBCXX_ASSERTIONS)
get_target_property(sbmpc_sources sbmpc SOURCES)
# Relative to the source folder, except the generated view assets (absolute, in the build folder;
# made by the sbmpc target's custom command, hence the dependency).
set(sbmpc_fuzz_sources "")
foreach(f IN LISTS sbmpc_sources)
  if(IS_ABSOLUTE "${f}")
    list(APPEND sbmpc_fuzz_sources "${f}")
  else()
    list(APPEND sbmpc_fuzz_sources "${CMAKE_SOURCE_DIR}/${f}")
  endif()
endforeach()
add_library(sbmpc_fuzz_lib STATIC ${sbmpc_fuzz_sources})
add_dependencies(sbmpc_fuzz_lib sbmpc)
target_compile_features(sbmpc_fuzz_lib PUBLIC cxx_std_20)
target_link_libraries(sbmpc_fuzz_lib PUBLIC sbmpc_core PRIVATE fcl nlohmann_json::nlohmann_json sbmpc_warnings)
target_compile_options(sbmpc_fuzz_lib PUBLIC ${SBMPC_FUZZ_FLAGS} PRIVATE -fsanitize=fuzzer-no-link)
target_link_options(sbmpc_fuzz_lib PUBLIC -fsanitize=${SBMPC_FUZZ_SANITIZERS})

# Budget of each CTest run: about a minute for both (README, "Fuzzing").
set(SBMPC_FUZZ_SECONDS 25 CACHE STRING "-max_total_time of each fuzz:<target> CTest")
foreach(t IN LISTS SBMPC_FUZZ_TARGETS)
  add_executable(fuzz_${t} fuzz_${t}.cpp)
  target_link_libraries(fuzz_${t} PRIVATE sbmpc_fuzz_lib sbmpc_warnings)
  target_compile_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  target_link_options(fuzz_${t} PRIVATE -fsanitize=fuzzer)
  # New inputs go to a scratch corpus in the build tree; the repository's corpus is only read.
  add_test(NAME fuzz:${t}
           COMMAND ${CMAKE_COMMAND} -DFUZZER=$<TARGET_FILE:fuzz_${t}> -DSECONDS=${SBMPC_FUZZ_SECONDS}
                   -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/fuzz-work/${t}
                   -DDICT=${CMAKE_CURRENT_SOURCE_DIR}/${t}.dict
                   "-DCORPUS=${SBMPC_FUZZ_DATA}/fuzz/${t};${SBMPC_FUZZ_SEEDS_${t}}"
                   -P ${CMAKE_CURRENT_SOURCE_DIR}/run_fuzzer.cmake)
  set_tests_properties(fuzz:${t} PROPERTIES LABELS fuzz TIMEOUT 300)
endforeach()
