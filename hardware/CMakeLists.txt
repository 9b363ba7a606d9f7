# CAN buses (SocketCAN, SLCAN, in-memory), the CANSimple codec, the ODrive backend and the
# ODrive emulator. Depends on core and robot only (docs/architecture.md).
file(GLOB hardware_sources CONFIGURE_DEPENDS src/*.cpp)
wheg_library(hardware
  SOURCES ${hardware_sources}
  PUBLIC_DEPS wheg::core wheg::robot
  DEPS Threads::Threads nlohmann_json::nlohmann_json)
