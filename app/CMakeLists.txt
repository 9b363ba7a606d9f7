# Every app/cmd_<name>.cpp is a subcommand: the list below is generated from the files so
# that adding a command is adding one file (see command.hpp).
file(GLOB command_sources CONFIGURE_DEPENDS cmd_*.cpp)
set(command_list "")
set(command_decls "")
foreach(file ${command_sources})
  get_filename_component(stem "${file}" NAME_WE)
  string(REGEX REPLACE "^cmd_" "" id "${stem}")
  string(APPEND command_list "WHEG_COMMAND(${id})\n")
  string(APPEND command_decls "int cmd_${id}(CommandContext&);\nconst char* cmd_${id}_summary();\n")
endforeach()
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/commands.inc" CONTENT "${command_list}")
file(CONFIGURE OUTPUT "${CMAKE_CURRENT_BINARY_DIR}/generated/commands.hpp"
     CONTENT "#pragma once\n#include \"command.hpp\"\nnamespace wheg::app {\n${command_decls}}\n")

file(GLOB app_support CONFIGURE_DEPENDS *.cpp)
list(FILTER app_support EXCLUDE REGEX "/cmd_[^/]*\\.cpp$")
add_executable(wheg ${app_support} ${command_sources})
target_include_directories(wheg PRIVATE "${CMAKE_CURRENT_SOURCE_DIR}"
                                        "${CMAKE_CURRENT_BINARY_DIR}/generated")
target_compile_definitions(wheg PRIVATE WHEG_ASSET_DIR="${WHEG_ASSET_DIR}"
                                        WHEG_PLUGIN_DIR="${WHEG_PLUGIN_DIR}"
                                        WHEG_WEB_ROOT="${CMAKE_SOURCE_DIR}/web/dist")
# app/ is the only place that wires concrete types together: it links whatever exists.
foreach(lib core robot controller_host engine hardware net)
  if(TARGET ${lib})
    target_link_libraries(wheg PRIVATE ${lib})
  endif()
endforeach()
target_link_libraries(wheg PRIVATE Threads::Threads)
wheg_target_defaults(wheg)
install(TARGETS wheg RUNTIME DESTINATION ${CMAKE_INSTALL_BINDIR})
