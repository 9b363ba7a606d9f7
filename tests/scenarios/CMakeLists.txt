# Scenario runner tests (docs/scenarios.md): parsing and every class of bad input, metrics
# and expectations, the CSV recorder and the reports are `unit`; tiny scenarios run end to
# end through the runner (and through the `wheg run` binary) are `integration`.
set(scenario_data "${CMAKE_CURRENT_SOURCE_DIR}/data")

wheg_test(scenarios_unit_tests
  SOURCES scenario_parse_test.cpp metrics_test.cpp recorder_test.cpp report_test.cpp
          convergence_test.cpp turn_climb_metrics_test.cpp
  DEPS wheg::engine wheg::controller_host wheg::robot wheg::core
  LABELS unit)
target_compile_definitions(scenarios_unit_tests PRIVATE WHEG_SCENARIO_DATA="${scenario_data}")

wheg_test(scenarios_run_tests
  SOURCES runner_test.cpp
  DEPS wheg::engine wheg::controller_host wheg::robot wheg::core
  LABELS integration)
target_compile_definitions(scenarios_run_tests PRIVATE WHEG_SCENARIO_DATA="${scenario_data}")

# `wheg run` itself: exit codes 0 / 1 / 2, the files it writes, JUnit.
if(TARGET wheg)
  foreach(case pass fail bad axle)
    add_test(NAME scenarios_cli_${case}
             COMMAND ${CMAKE_COMMAND}
                     -DWHEG=$<TARGET_FILE:wheg>
                     -DCASE=${case}
                     -DDATA=${scenario_data}
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/cli_${case}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.cmake)
    set_tests_properties(scenarios_cli_${case} PROPERTIES LABELS integration TIMEOUT 120)
  endforeach()
endif()

# `wheg converge --check`: the exact hinge at 1 ms agrees with 0.5 ms on a short flat run;
# the bushing claimed to agree is caught; a variant the world refuses stops the study.
if(TARGET wheg)
  foreach(case agree disagree bad)
    add_test(NAME converge_cli_${case}
             COMMAND ${CMAKE_COMMAND}
                     -DWHEG=$<TARGET_FILE:wheg>
                     -DCASE=${case}
                     -DDATA=${scenario_data}
                     -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/converge_${case}
                     -P ${CMAKE_CURRENT_SOURCE_DIR}/converge_test.cmake)
    set_tests_properties(converge_cli_${case} PROPERTIES LABELS slow TIMEOUT 300)
  endforeach()
endif()
