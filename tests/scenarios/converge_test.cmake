# Runs `wheg converge --check` on a short study and checks its exit code and outputs.
# -DWHEG=<binary> -DCASE=agree|disagree|bad -DDATA=<folder> -DWORK_DIR=<folder>
file(REMOVE_RECURSE "${WORK_DIR}")
file(MAKE_DIRECTORY "${WORK_DIR}")
if(CASE STREQUAL "bad")
  # A variant the world refuses (a bushing far too stiff for the step) stops the study
  # before any trial, naming the variant, the scenario and the limit.
  file(WRITE "${WORK_DIR}/bad.json" "{\"name\": \"bad\", \"scenarios\": [\"${DATA}/../../../assets/scenarios/paper/flat-straight-hopf.json\"], \"reference\": \"stiff\", \"variants\": [{\"name\": \"stiff\", \"fidelity\": \"articulated\", \"physics\": {\"axle\": \"bushing\", \"axle_stiffness_n_m\": 5e6}}]}")
  execute_process(COMMAND "${WHEG}" converge "${WORK_DIR}/bad.json" --check
                  RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
  message(STATUS "stdout:\n${out}\nstderr:\n${err}")
  if(NOT rc EQUAL 2)
    message(FATAL_ERROR "wheg converge exited ${rc}, expected 2")
  endif()
  if(NOT err MATCHES "variant stiff, scenario flat-straight-hopf" OR NOT err MATCHES "axle_stiffness_n_m")
    message(FATAL_ERROR "the error does not name the variant, scenario and option: ${err}")
  endif()
  return()
endif()
if(CASE STREQUAL "agree")
  set(expected_rc 0)
else()
  set(expected_rc 1)
endif()
execute_process(COMMAND "${WHEG}" converge "${DATA}/studies/${CASE}.json" --check --jobs 2
                        --out "${WORK_DIR}/out"
                RESULT_VARIABLE rc OUTPUT_VARIABLE out ERROR_VARIABLE err)
message(STATUS "stdout:\n${out}\nstderr:\n${err}")
if(NOT rc EQUAL expected_rc)
  message(FATAL_ERROR "wheg converge exited ${rc}, expected ${expected_rc}")
endif()
foreach(f convergence.json convergence.md)
  if(NOT EXISTS "${WORK_DIR}/out/${f}")
    message(FATAL_ERROR "missing ${f}")
  endif()
endforeach()
if(CASE STREQUAL "disagree" AND NOT out MATCHES "height_sd_m [0-9.e+-]+ \\+- [0-9.e+-]+ OUT")
  message(FATAL_ERROR "the bushing's height SD is not marked OUT")
endif()
