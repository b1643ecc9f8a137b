# The Python package's tests (pytest, one CTest per file) and the Python
# examples, label `python`. PYTHONPATH is the build tree's python folder;
# SBMPC_CLI is the built command line the results are compared with.
set(_sbmpc_py_env "PYTHONPATH=${SBMPC_PYTHON_DIR}" "SBMPC_DATA_DIR=${CMAKE_SOURCE_DIR}/tests/data"
    "MPLBACKEND=Agg")
if(TARGET sbmpc_cli)
  list(APPEND _sbmpc_py_env "SBMPC_CLI=$<TARGET_FILE:sbmpc_cli>")
endif()
foreach(name test_files test_typed test_python_model test_gil test_view)
  add_test(NAME python:${name}
           COMMAND ${Python3_EXECUTABLE} -m pytest -q -p no:cacheprovider ${CMAKE_CURRENT_SOURCE_DIR}/${name}.py)
  set_tests_properties(python:${name} PROPERTIES LABELS python ENVIRONMENT "${_sbmpc_py_env}")
endforeach()

set(_sbmpc_py_examples ${CMAKE_SOURCE_DIR}/examples/python)
add_test(NAME python:example-table_4_3
         COMMAND ${Python3_EXECUTABLE} ${_sbmpc_py_examples}/table_4_3.py --out ${CMAKE_CURRENT_BINARY_DIR}/table_4_3.png
                 --expect-successes 100)
add_test(NAME python:example-closed_loop
         COMMAND ${Python3_EXECUTABLE} ${_sbmpc_py_examples}/closed_loop.py --out ${CMAKE_CURRENT_BINARY_DIR}/closed_loop.png
                 --expect-goal-reached 20)
set_tests_properties(python:example-table_4_3 python:example-closed_loop PROPERTIES LABELS python
                     ENVIRONMENT "${_sbmpc_py_env}")
