# The Python package `sbmpc` (pybind11 extension sbmpc._sbmpc + sbmpc/__init__.py),
# laid out in <build>/python/sbmpc so that PYTHONPATH=<build>/python finds it,
# and installed (component `python`) into SBMPC_PYTHON_INSTALL_DIR.
set(SBMPC_PYTHON_DIR ${PROJECT_BINARY_DIR}/python CACHE INTERNAL "Build-tree folder for PYTHONPATH")

# One translation unit per concern, so they compile in parallel.
pybind11_add_module(sbmpc_python MODULE NO_EXTRAS
  module.cpp models.cpp python_model.cpp world.cpp planner.cpp controller.cpp io.cpp)
set_target_properties(sbmpc_python PROPERTIES
  OUTPUT_NAME _sbmpc
  LIBRARY_OUTPUT_DIRECTORY ${SBMPC_PYTHON_DIR}/sbmpc
  CXX_VISIBILITY_PRESET hidden VISIBILITY_INLINES_HIDDEN ON CXX_EXTENSIONS OFF)
target_compile_features(sbmpc_python PRIVATE cxx_std_20)
# pybind11, Python and Eigen come in as imported targets, hence as system headers
# (their warnings do not trip SBMPC_WARNINGS_AS_ERRORS).
target_link_libraries(sbmpc_python PRIVATE sbmpc sbmpc_warnings)

configure_file(sbmpc/__init__.py ${SBMPC_PYTHON_DIR}/sbmpc/__init__.py COPYONLY)

# Default install folder: the interpreter's own site folder under the install
# prefix (Debian 12, prefix /usr/local: lib/python3.11/dist-packages, which
# /usr/bin/python3 searches without PYTHONPATH), relative so --prefix applies.
if(NOT SBMPC_PYTHON_INSTALL_DIR)
  execute_process(COMMAND ${Python3_EXECUTABLE} -c "import sysconfig; print(sysconfig.get_path('platlib'))"
                  OUTPUT_VARIABLE _sbmpc_platlib OUTPUT_STRIP_TRAILING_WHITESPACE)
  file(RELATIVE_PATH _sbmpc_rel "${CMAKE_INSTALL_PREFIX}" "${_sbmpc_platlib}")
  if(_sbmpc_platlib AND NOT _sbmpc_rel MATCHES "^\\.\\.")
    set(_sbmpc_default "${_sbmpc_rel}")
  else()
    set(_sbmpc_default "${CMAKE_INSTALL_LIBDIR}/python${Python3_VERSION_MAJOR}.${Python3_VERSION_MINOR}/site-packages")
  endif()
  set(SBMPC_PYTHON_INSTALL_DIR "${_sbmpc_default}" CACHE STRING
      "Where `cmake --install --component python` puts the sbmpc package (relative: under the prefix)")
endif()
install(TARGETS sbmpc_python LIBRARY DESTINATION ${SBMPC_PYTHON_INSTALL_DIR}/sbmpc COMPONENT python)
install(FILES sbmpc/__init__.py DESTINATION ${SBMPC_PYTHON_INSTALL_DIR}/sbmpc COMPONENT python)
