# Controller plugins (docs/controllers.md): the C ABI header and its C++ wrapper
# (controller_api, installed for out-of-tree plugins), the shared CPG pieces (cpg), the host
# that loads plugins behind wheg::Controller (controller_host), and the built-in plugins,
# which are built and loaded exactly like third-party ones.

add_library(controller_api INTERFACE)
add_library(wheg::controller_api ALIAS controller_api)
target_include_directories(controller_api INTERFACE
  "$<BUILD_INTERFACE:${CMAKE_CURRENT_SOURCE_DIR}/api/include>"
  "$<INSTALL_INTERFACE:${CMAKE_INSTALL_INCLUDEDIR}>")
# The wrapper header needs C++17 only, so a lab's plugin is not forced onto C++20.
target_compile_features(controller_api INTERFACE cxx_std_17)

add_subdirectory(cpg)
add_subdirectory(host)

# wheg_controller_plugin(NAME SOURCES ... [DEPS ...] [OUTPUT_DIR dir])
# A plugin as a MODULE library named <NAME>.so in OUTPUT_DIR (default ${WHEG_PLUGIN_DIR}),
# exporting nothing but its entry point.
function(wheg_controller_plugin name)
  cmake_parse_arguments(ARG "" "OUTPUT_DIR;TARGET" "SOURCES;DEPS" ${ARGN})
  if(NOT ARG_OUTPUT_DIR)
    set(ARG_OUTPUT_DIR "${WHEG_PLUGIN_DIR}")
  endif()
  if(NOT ARG_TARGET)
    set(ARG_TARGET controller_${name})
  endif()
  add_library(${ARG_TARGET} MODULE ${ARG_SOURCES})
  target_link_libraries(${ARG_TARGET} PRIVATE controller_api ${ARG_DEPS})
  set_target_properties(${ARG_TARGET} PROPERTIES
    PREFIX ""
    OUTPUT_NAME ${name}
    LIBRARY_OUTPUT_DIRECTORY "${ARG_OUTPUT_DIR}"
    CXX_VISIBILITY_PRESET hidden
    VISIBILITY_INLINES_HIDDEN ON)
  wheg_target_defaults(${ARG_TARGET})
endfunction()

set(WHEG_BUILTIN_CONTROLLERS direct kuramoto hopf vanderpol)
foreach(controller ${WHEG_BUILTIN_CONTROLLERS})
  wheg_controller_plugin(${controller} SOURCES ${controller}/${controller}.cpp DEPS cpg)
  # Anything that links the host (the wheg binary, tests, benchmarks) gets the plugins built.
  add_dependencies(controller_host controller_${controller})
  install(TARGETS controller_${controller}
          LIBRARY DESTINATION ${CMAKE_INSTALL_LIBDIR}/wheg/plugins COMPONENT controller_plugins)
endforeach()

# Installed package: find_package(wheg) gives wheg::controller_api.
include(CMakePackageConfigHelpers)
set(wheg_cmake_dir ${CMAKE_INSTALL_LIBDIR}/cmake/wheg)
install(TARGETS controller_api EXPORT whegTargets COMPONENT controller_api)
install(FILES api/include/wheg/controller_api.h api/include/wheg/controller_plugin.hpp
        DESTINATION ${CMAKE_INSTALL_INCLUDEDIR}/wheg COMPONENT controller_api)
install(EXPORT whegTargets NAMESPACE wheg:: DESTINATION ${wheg_cmake_dir}
        COMPONENT controller_api)
configure_package_config_file("${PROJECT_SOURCE_DIR}/cmake/whegConfig.cmake.in"
                              "${CMAKE_CURRENT_BINARY_DIR}/whegConfig.cmake"
                              INSTALL_DESTINATION ${wheg_cmake_dir})
write_basic_package_version_file("${CMAKE_CURRENT_BINARY_DIR}/whegConfigVersion.cmake"
                                 VERSION ${PROJECT_VERSION} COMPATIBILITY SameMajorVersion)
install(FILES "${CMAKE_CURRENT_BINARY_DIR}/whegConfig.cmake"
              "${CMAKE_CURRENT_BINARY_DIR}/whegConfigVersion.cmake"
        DESTINATION ${wheg_cmake_dir} COMPONENT controller_api)
