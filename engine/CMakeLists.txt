# The ODE world: robot models (articulated and reduced), terrain, obstacles, contacts,
# actuator and sensor models, the scene reader and SimBackend.
find_package(PkgConfig REQUIRED)
pkg_check_modules(ODE REQUIRED IMPORTED_TARGET ode>=0.16)
find_package(assimp REQUIRED)

# ODE's and assimp's headers come in as SYSTEM includes so their warnings never fail our build.
foreach(dep PkgConfig::ODE assimp::assimp)
  get_target_property(dep_includes ${dep} INTERFACE_INCLUDE_DIRECTORIES)
  if(dep_includes)
    set_target_properties(${dep} PROPERTIES INTERFACE_SYSTEM_INCLUDE_DIRECTORIES "${dep_includes}")
  endif()
endforeach()

file(GLOB engine_sources CONFIGURE_DEPENDS src/*.cpp)
wheg_library(engine
  SOURCES ${engine_sources}
  PUBLIC_DEPS wheg::core wheg::robot
  DEPS PkgConfig::ODE assimp::assimp nlohmann_json::nlohmann_json Threads::Threads)
