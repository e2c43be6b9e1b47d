# The flight-controller link: FcLink (a pure state machine over MAVLink frames and time) and the
# thin UDP socket adapter the daemon drives it with.
topex_add_library(topex_fc
  SOURCES endpoint.cpp udp_socket.cpp fc_link.cpp
  PUBLIC_DEPS topex_mavlink Eigen3::Eigen)
