# ctest script: install the controller API of this build into a fresh prefix, configure
# and build tests/controllers/example_plugin against it with find_package(wheg), then load
# both results (the ABI 2 plugin and its ABI 1 build) through the host. Variables:
# BUILD_DIR, WORK_DIR, SOURCE_DIR, LOAD_CHECK, CXX_COMPILER, CXX_FLAGS, LAUNCHER, GENERATOR.

set(prefix "${WORK_DIR}/prefix")
set(example_build "${WORK_DIR}/build")
file(REMOVE_RECURSE "${WORK_DIR}")

function(run step)
  execute_process(COMMAND ${ARGN} RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  if(NOT rc EQUAL 0)
    message(FATAL_ERROR "${step} failed (${rc}):\n${out}\n${err}")
  endif()
  message(STATUS "${step}: ok")
endfunction()

run(install ${CMAKE_COMMAND} --install "${BUILD_DIR}" --prefix "${prefix}"
    --component controller_api)
if(NOT EXISTS "${prefix}/include/wheg/controller_api.h")
  message(FATAL_ERROR "install did not put the header in ${prefix}/include/wheg")
endif()

set(configure_args -S "${SOURCE_DIR}" -B "${example_build}" -G "${GENERATOR}"
    "-DCMAKE_PREFIX_PATH=${prefix}" "-DCMAKE_CXX_COMPILER=${CXX_COMPILER}"
    "-DCMAKE_CXX_FLAGS=${CXX_FLAGS}" -DCMAKE_BUILD_TYPE=Release)
if(LAUNCHER)
  list(APPEND configure_args "-DCMAKE_CXX_COMPILER_LAUNCHER=${LAUNCHER}")
endif()
run(configure ${CMAKE_COMMAND} ${configure_args})
run(build ${CMAKE_COMMAND} --build "${example_build}")
run(load "${LOAD_CHECK}" "${example_build}/example_roll.so" 2)
run(load_v1 "${LOAD_CHECK}" "${example_build}/example_roll_v1.so" 1)
