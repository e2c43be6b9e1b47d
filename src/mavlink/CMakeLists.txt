# The MAVLink 2 codec: pure functions and plain structs, no sockets, threads or clocks.
topex_add_library(topex_mavlink
  SOURCES frame.cpp messages.cpp)
