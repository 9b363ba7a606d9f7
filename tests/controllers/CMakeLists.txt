# Broken plugins, each in its own folder so that a test can load exactly one of them (and
# so that none ever lands in ${WHEG_PLUGIN_DIR}, where `wheg controllers` would list it).
set(broken_dir "${CMAKE_CURRENT_BINARY_DIR}/broken")
set(broken_cases hold wrong_abi no_entry raw_throw wrapped_throw nan_output duplicate_name
    bad_default short_table picky v1_hold)
set(broken_targets "")
foreach(case ${broken_cases})
  string(TOUPPER "${case}" macro)
  wheg_controller_plugin(${case} TARGET test_broken_${case} SOURCES broken/broken_plugin.cpp
                         OUTPUT_DIR "${broken_dir}/${case}")
  target_compile_definitions(test_broken_${case} PRIVATE BROKEN_${macro})
  list(APPEND broken_targets test_broken_${case})
endforeach()

wheg_test(controllers_tests
  SOURCES host_test.cpp cpg_test.cpp live_params_test.cpp loop_test.cpp alloc_test.cpp
  DEPS wheg::controller_host wheg::controller_api wheg::robot wheg::core)
target_compile_definitions(controllers_tests PRIVATE WHEG_BROKEN_PLUGIN_DIR="${broken_dir}")
add_dependencies(controllers_tests ${broken_targets})

# Out of tree: install the API, build tests/controllers/example_plugin against it, load it.
add_executable(controller_load_check load_check.cpp)
target_link_libraries(controller_load_check PRIVATE wheg::controller_host wheg::robot)
wheg_target_defaults(controller_load_check)
add_test(NAME controllers_out_of_tree_plugin
         COMMAND ${CMAKE_COMMAND}
                 -DBUILD_DIR=${CMAKE_BINARY_DIR}
                 -DWORK_DIR=${CMAKE_CURRENT_BINARY_DIR}/out_of_tree
                 -DSOURCE_DIR=${CMAKE_CURRENT_SOURCE_DIR}/example_plugin
                 -DLOAD_CHECK=$<TARGET_FILE:controller_load_check>
                 -DCXX_COMPILER=${CMAKE_CXX_COMPILER}
                 "-DCXX_FLAGS=${CMAKE_CXX_FLAGS}"
                 "-DLAUNCHER=${CMAKE_CXX_COMPILER_LAUNCHER}"
                 "-DGENERATOR=${CMAKE_GENERATOR}"
                 -P ${CMAKE_CURRENT_SOURCE_DIR}/oot_plugin_test.cmake)
set_tests_properties(controllers_out_of_tree_plugin PROPERTIES LABELS integration TIMEOUT 300)
