# Peer exploration planners for the benchmark (frontier, gbplanner-style).
topex_add_library(topex_peers
  SOURCES frontier_planner.cpp gb_planner.cpp
  PUBLIC_DEPS topex_planning topex_graph topex_mapping Eigen3::Eigen)
