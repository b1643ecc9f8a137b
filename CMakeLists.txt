cmake_minimum_required(VERSION 3.22)
project(sbmpc VERSION 0.1.0 DESCRIPTION "Sampling-Based Model Predictive Control" LANGUAGES CXX)

option(SBMPC_BUILD_TESTS "Build the unit tests" ${PROJECT_IS_TOP_LEVEL})
option(SBMPC_BUILD_EXAMPLES "Build the dissertation reproductions" ${PROJECT_IS_TOP_LEVEL})
option(SBMPC_BUILD_BENCHMARKS "Build the Google Benchmark suite" ${PROJECT_IS_TOP_LEVEL})
option(SBMPC_BUILD_CLI "Build the sbmpc command-line tool" ${PROJECT_IS_TOP_LEVEL})
# Python bindings (src/python): on by default when pybind11 and the Python headers are found.
# /usr/bin/python3 (Debian's, for which pybind11-dev and python3-numpy are installed) is
# preferred over another python3 first on PATH; set Python3_EXECUTABLE to choose another.
set(_sbmpc_python_default OFF)
if(PROJECT_IS_TOP_LEVEL AND NOT DEFINED SBMPC_BUILD_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.8 QUIET COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG QUIET)
  if(Python3_FOUND AND pybind11_FOUND)
    set(_sbmpc_python_default ON)
  endif()
endif()
option(SBMPC_BUILD_PYTHON "Build the Python bindings (needs pybind11 and the Python headers)" ${_sbmpc_python_default})
option(SBMPC_WARNINGS_AS_ERRORS "Treat compiler warnings as errors" OFF)
# libFuzzer targets in tests/fuzz (clang only; the corpus replay tests are built in every build).
option(SBMPC_BUILD_FUZZERS "Build the libFuzzer targets (clang only)" OFF)

if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()

include(GNUInstallDirs)
include(CMakePackageConfigHelpers)

# All dependencies come from Debian packages (see cmake/install-deps.sh); nothing is downloaded.
find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(fcl 0.7 REQUIRED)
find_package(nlohmann_json 3 REQUIRED)

add_library(sbmpc_warnings INTERFACE)
target_compile_options(sbmpc_warnings INTERFACE -Wall -Wextra -Wpedantic
                       $<$<BOOL:${SBMPC_WARNINGS_AS_ERRORS}>:-Werror>)

# sbmpc::core: the header-only templated SBMPO core (Eigen only, no FCL, no I/O).
add_library(sbmpc_core INTERFACE)
add_library(sbmpc::core ALIAS sbmpc_core)
set_target_properties(sbmpc_core PROPERTIES EXPORT_NAME core)
target_compile_features(sbmpc_core INTERFACE cxx_std_20)
target_include_directories(sbmpc_core INTERFACE
  $<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/include>
  $<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>)
target_link_libraries(sbmpc_core INTERFACE Eigen3::Eigen)
# Replay exactness (README, "Replay exactness and compiler flags"): the search's rollout
# and sbmpc::simulate() must round identically, so no FMA contraction in any consumer.
target_compile_options(sbmpc_core INTERFACE $<$<COMPILE_LANG_AND_ID:CXX,GNU,Clang,AppleClang>:-ffp-contract=off>)

# sbmpc::sbmpc: the core plus the compiled part (FCL world, JSON I/O) in src/.
add_library(sbmpc
  src/collision/world.cpp
  src/collision/world_fcl.cpp
  src/collision/broad_phase.cpp
  src/collision/polygon.cpp
  src/collision/heightmap.cpp
  src/collision/fcl_reference.cpp
  src/io/scenario.cpp
  src/io/json_detail.cpp
  src/io/atomic_file.cpp
  src/io/result.cpp
  src/io/run.cpp
  src/io/closed_loop.cpp
  src/io/view.cpp
  ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.cpp
)
add_library(sbmpc::sbmpc ALIAS sbmpc)
# The viewer page (`sbmpc view`, sbmpc/io/view.hpp) is one self-contained HTML file: three.js and
# its OrbitControls (Debian's libjs-three, r111) and the project's viewer script are embedded into
# the library at build time (cmake/embed_text.cmake), never read or downloaded when a view is made.
find_file(SBMPC_THREE_JS three.min.js PATHS /usr/share/javascript/three NO_DEFAULT_PATH)
find_file(SBMPC_ORBIT_CONTROLS_JS OrbitControls.js PATHS /usr/share/javascript/three/examples/js/controls
          NO_DEFAULT_PATH)
if(NOT SBMPC_THREE_JS OR NOT SBMPC_ORBIT_CONTROLS_JS)
  message(FATAL_ERROR "three.js not found (/usr/share/javascript/three/three.min.js and "
                      "examples/js/controls/OrbitControls.js): install the Debian package libjs-three "
                      "(cmake/install-deps.sh), or set SBMPC_THREE_JS and SBMPC_ORBIT_CONTROLS_JS")
endif()
set(SBMPC_VIEW_ASSETS three ${SBMPC_THREE_JS} orbit_controls ${SBMPC_ORBIT_CONTROLS_JS}
    viewer_js ${CMAKE_CURRENT_SOURCE_DIR}/src/io/view/viewer.js
    viewer_css ${CMAKE_CURRENT_SOURCE_DIR}/src/io/view/viewer.css)
set(names "")
set(files "")
foreach(item IN LISTS SBMPC_VIEW_ASSETS)
  if(item MATCHES "/")
    list(APPEND files ${item})
  else()
    list(APPEND names ${item})
  endif()
endforeach()
string(REPLACE ";" "|" names_arg "${names}")
string(REPLACE ";" "|" files_arg "${files}")
add_custom_command(
  OUTPUT ${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.cpp
  COMMAND ${CMAKE_COMMAND} "-DNAMES=${names_arg}" "-DFILES=${files_arg}"
          -DOUTPUT=${CMAKE_CURRENT_BINARY_DIR}/generated/view_assets.cpp
          -P ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  DEPENDS ${files} ${CMAKE_CURRENT_SOURCE_DIR}/cmake/embed_text.cmake
  COMMENT "Embedding three.js and the viewer script (sbmpc view)"
  VERBATIM)
target_compile_features(sbmpc PUBLIC cxx_std_20)
set_target_properties(sbmpc PROPERTIES CXX_EXTENSIONS OFF POSITION_INDEPENDENT_CODE ON
                      EXPORT_NAME sbmpc VERSION ${PROJECT_VERSION})
target_link_libraries(sbmpc PUBLIC sbmpc_core PRIVATE fcl nlohmann_json::nlohmann_json
                      $<BUILD_INTERFACE:sbmpc_warnings>)

if(SBMPC_BUILD_CLI)
  find_package(CLI11 2 REQUIRED)
  find_package(Threads REQUIRED)
  add_executable(sbmpc_cli src/cli/main.cpp)
  set_target_properties(sbmpc_cli PROPERTIES OUTPUT_NAME sbmpc)
  target_link_libraries(sbmpc_cli PRIVATE sbmpc CLI11::CLI11 nlohmann_json::nlohmann_json Threads::Threads sbmpc_warnings)
  # The CLI never asks FCL (World's *_fcl reference queries live in their own object file,
  # src/collision/world_fcl.cpp): with --as-needed libfcl, libccd and liboctomap are not even
  # loaded, which is most of the dynamic loader's work at start-up (a cold `sbmpc plan`).
  if(NOT BUILD_SHARED_LIBS AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
    target_link_options(sbmpc_cli PRIVATE LINKER:--as-needed)
  endif()
  install(TARGETS sbmpc_cli RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
endif()

# Installation and the CMake package, by component (cmake/sbmpcConfig.cmake.in):
#   find_package(sbmpc CONFIG REQUIRED)                  -> sbmpc::sbmpc (+ sbmpc::core); needs Eigen3, fcl, nlohmann_json
#   find_package(sbmpc CONFIG REQUIRED COMPONENTS core)  -> sbmpc::core only; needs Eigen3 only
# Two export sets, so that loading the core never references fcl or nlohmann_json targets.
install(TARGETS sbmpc_core EXPORT sbmpcCoreTargets)
install(TARGETS sbmpc EXPORT sbmpcTargets
        ARCHIVE DESTINATION ${CMAKE_INSTALL_LIBDIR}
        LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}
        RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
# include/sbmpc/python is the extension module's own (it needs pybind11): not part of the C++ package.
install(DIRECTORY include/sbmpc DESTINATION ${CMAKE_INSTALL_INCLUDEDIR} PATTERN python EXCLUDE)
set(SBMPC_CMAKE_DIR ${CMAKE_INSTALL_LIBDIR}/cmake/sbmpc)
install(EXPORT sbmpcCoreTargets NAMESPACE sbmpc:: DESTINATION ${SBMPC_CMAKE_DIR})
install(EXPORT sbmpcTargets NAMESPACE sbmpc:: DESTINATION ${SBMPC_CMAKE_DIR})
configure_package_config_file(cmake/sbmpcConfig.cmake.in ${CMAKE_CURRENT_BINARY_DIR}/sbmpcConfig.cmake
                              INSTALL_DESTINATION ${SBMPC_CMAKE_DIR})
write_basic_package_version_file(${CMAKE_CURRENT_BINARY_DIR}/sbmpcConfigVersion.cmake
                                 COMPATIBILITY SameMinorVersion)
install(FILES ${CMAKE_CURRENT_BINARY_DIR}/sbmpcConfig.cmake ${CMAKE_CURRENT_BINARY_DIR}/sbmpcConfigVersion.cmake
        DESTINATION ${SBMPC_CMAKE_DIR})

if(SBMPC_BUILD_PYTHON)
  if(NOT DEFINED Python3_EXECUTABLE AND EXISTS /usr/bin/python3)
    set(Python3_EXECUTABLE /usr/bin/python3)
  endif()
  find_package(Python3 3.8 REQUIRED COMPONENTS Interpreter Development.Module)
  find_package(pybind11 2.6 CONFIG REQUIRED)
  add_subdirectory(src/python)
endif()

if(SBMPC_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
if(SBMPC_BUILD_EXAMPLES)
  add_subdirectory(examples)
endif()
if(SBMPC_BUILD_BENCHMARKS)
  add_subdirectory(benchmarks)
endif()
