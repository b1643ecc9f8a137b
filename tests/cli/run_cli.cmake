# Runs the sbmpc command line once and checks its exit status (and optionally
# a substring of stderr and fields of a JSON file it wrote). Used by the
# cli:* tests in tests/CMakeLists.txt:
#   cmake -DSBMPC=<exe> -DARGS=a|b|c -DEXPECT_EXIT=N [-DEXPECT_STDERR=text]
#         [-DCLEAN_DIR=dir] [-DJSON_FILE=file -DJSON_CHECKS=key=value|key=value]
#         [-DJSON_STDOUT=ON] -P run_cli.cmake
# JSON_CHECKS keys may be nested (violation.kind); values are compared with string(JSON GET) (booleans read ON/OFF);
# the value NULL checks that the field is null; JSON_STDOUT parses stdout.
cmake_minimum_required(VERSION 3.22)
if(DEFINED CLEAN_DIR)
  file(REMOVE_RECURSE "${CLEAN_DIR}")
  file(MAKE_DIRECTORY "${CLEAN_DIR}")
endif()
string(REPLACE "|" ";" args "${ARGS}")
execute_process(COMMAND "${SBMPC}" ${args}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "sbmpc ${args}\n-- exit: ${rc}\n-- stderr:\n${err}")
if(NOT rc STREQUAL "${EXPECT_EXIT}")
  message(FATAL_ERROR "expected exit status ${EXPECT_EXIT}, got '${rc}'")
endif()
if(DEFINED EXPECT_STDERR)
  string(FIND "${err}" "${EXPECT_STDERR}" pos)
  if(pos EQUAL -1)
    message(FATAL_ERROR "stderr does not contain '${EXPECT_STDERR}'")
  endif()
endif()
if(JSON_STDOUT)
  string(JSON format ERROR_VARIABLE jerr GET "${out}" format)
  if(jerr OR NOT format STREQUAL "sbmpc-result/1")
    message(FATAL_ERROR "stdout is not a result document: ${jerr}\n${out}")
  endif()
endif()
if(DEFINED JSON_FILE)
  if(NOT EXISTS "${JSON_FILE}")
    message(FATAL_ERROR "expected output file ${JSON_FILE} does not exist")
  endif()
  file(READ "${JSON_FILE}" doc)
  string(REPLACE "|" ";" checks "${JSON_CHECKS}")
  foreach(check IN LISTS checks)
    string(FIND "${check}" "=" eq)
    string(SUBSTRING "${check}" 0 ${eq} key)
    math(EXPR vpos "${eq} + 1")
    string(SUBSTRING "${check}" ${vpos} -1 want)
    string(REPLACE "." ";" key "${key}")  # nested fields: violation.kind
    if(want STREQUAL "NULL")
      string(JSON got ERROR_VARIABLE jerr TYPE "${doc}" ${key})
    else()
      string(JSON got ERROR_VARIABLE jerr GET "${doc}" ${key})
    endif()
    if(jerr OR NOT got STREQUAL want)
      message(FATAL_ERROR "${JSON_FILE}: ${key} is '${got}', expected '${want}' ${jerr}")
    endif()
  endforeach()
endif()
