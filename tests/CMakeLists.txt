find_package(GTest REQUIRED)
include(GoogleTest)

# Tests mirror the source folders; each folder's tests appear once it has some.
foreach(folder core robot controllers engine scenarios hardware net app sessions)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt")
    add_subdirectory(${folder})
  endif()
endforeach()
add_test(NAME docs_fact_citations COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/docs/check_fact_citations.py ${PROJECT_SOURCE_DIR})
set_tests_properties(docs_fact_citations PROPERTIES LABELS unit)
add_test(NAME scripts_authors_logs COMMAND python3 ${PROJECT_SOURCE_DIR}/tests/scripts/test_authors_logs.py)
set_tests_properties(scripts_authors_logs PROPERTIES LABELS unit)
