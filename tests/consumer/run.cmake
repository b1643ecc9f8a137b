# Installs the build tree into a scratch prefix, then, against it:
#  1. tests/consumer (find_package(sbmpc), sbmpc::sbmpc): configure, build, run;
#  2. tests/consumer/core (COMPONENTS core, sbmpc::core) with FCL made unfindable: configure, build, run;
#  3. tests/consumer with FCL made unfindable must fail to configure, naming fcl.
# It also checks the installed core export names no fcl/nlohmann_json target and carries -ffp-contract=off.
# Invoked by CTest with -DBUILD_DIR, -DSOURCE_DIR, -DWORK_DIR, -DCXX_COMPILER, -DCXX_FLAGS,
# -DLINK_FLAGS, -DBUILD_TYPE.
file(REMOVE_RECURSE "${WORK_DIR}")
execute_process(COMMAND "${CMAKE_COMMAND}" --install "${BUILD_DIR}" --prefix "${WORK_DIR}/prefix"
                RESULT_VARIABLE rc OUTPUT_QUIET)
if(rc)
  message(FATAL_ERROR "install failed: ${rc}")
endif()

file(GLOB_RECURSE core_export "${WORK_DIR}/prefix/*/sbmpcCoreTargets.cmake")
if(NOT core_export)
  message(FATAL_ERROR "no sbmpcCoreTargets.cmake installed under ${WORK_DIR}/prefix")
endif()
file(READ "${core_export}" text)
if(text MATCHES "fcl|nlohmann")
  message(FATAL_ERROR "${core_export} references fcl or nlohmann_json")
endif()
if(NOT text MATCHES "-ffp-contract=off")
  message(FATAL_ERROR "${core_export} does not carry -ffp-contract=off")
endif()

set(common "-DCMAKE_PREFIX_PATH=${WORK_DIR}/prefix" "-DCMAKE_BUILD_TYPE=${BUILD_TYPE}"
           "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" "-DCMAKE_EXE_LINKER_FLAGS=${LINK_FLAGS}")
if(CXX_COMPILER)
  list(APPEND common "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}")
endif()
# FCL unfindable: no find_package(fcl) succeeds, whatever the prefix path.
set(no_fcl -DCMAKE_DISABLE_FIND_PACKAGE_fcl=ON -Dfcl_DIR=/nonexistent)

# consumer(name source_dir extra_args...): configure, build and run one consumer.
function(consumer name source)
  execute_process(COMMAND "${CMAKE_COMMAND}" -S "${source}" -B "${WORK_DIR}/${name}" ${common} ${ARGN}
                  RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "configuring the ${name} consumer failed: ${rc}")
  endif()
  execute_process(COMMAND "${CMAKE_COMMAND}" --build "${WORK_DIR}/${name}" RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "building the ${name} consumer failed: ${rc}")
  endif()
  execute_process(COMMAND "${WORK_DIR}/${name}/${name}" RESULT_VARIABLE rc)
  if(rc)
    message(FATAL_ERROR "the ${name} consumer failed: ${rc}")
  endif()
endfunction()

consumer(consumer "${SOURCE_DIR}/tests/consumer")
consumer(core_consumer "${SOURCE_DIR}/tests/consumer/core" ${no_fcl})

# The full library without FCL: a clear configure-time failure, not a broken target.
execute_process(COMMAND "${CMAKE_COMMAND}" -S "${SOURCE_DIR}/tests/consumer" -B "${WORK_DIR}/consumer_no_fcl"
                        ${common} ${no_fcl}
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
if(NOT rc)
  message(FATAL_ERROR "find_package(sbmpc) succeeded with FCL unfindable")
endif()
if(NOT "${out}${err}" MATCHES "Component 'sbmpc' \\(target sbmpc::sbmpc\\) needs fcl")
  message(FATAL_ERROR "find_package(sbmpc) without FCL failed without naming fcl:\n${out}${err}")
endif()
message(STATUS "all consumers passed")
