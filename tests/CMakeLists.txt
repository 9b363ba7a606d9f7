find_package(GTest REQUIRED)
include(GoogleTest)

# Tests mirror the source folders; each folder's tests appear once it has some.
foreach(folder core robot controllers engine scenarios hardware net app sessions)
  if(EXISTS "${CMAKE_CURRENT_SOURCE_DIR}/${folder}/CMakeLists.txt")
    add_subdirectory(${folder})
  endif()
endforeach()
