# The simulator's side of hardware-in-the-loop: the vehicle's autopilot and LiDAR on the wire.
topex_add_library(topex_hil
  SOURCES vlp16_emulator.cpp autopilot_emulator.cpp
  PUBLIC_DEPS topex_sim topex_sensors topex_mavlink topex_fc Eigen3::Eigen)
