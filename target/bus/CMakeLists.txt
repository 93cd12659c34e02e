# The actuator bus: the CanBus interface, its SocketCAN and Unix-socket (fake) backends, and the
# per-tick JointBus layer over the MIT frame codec.
imp_library(imp_bus
  SOURCES can_bus.cpp socketcan_bus.cpp unix_can_bus.cpp joint_bus.cpp
  DEPS imp_can_codec imp_config)
