topex_add_library(topex_planning
  SOURCES local_planner.cpp global_planner.cpp coverage_sampler.cpp der_tracker.cpp
    graph_maintainer.cpp goal_planner.cpp path_safety.cpp nearest_frontier.cpp fan_weave.cpp explorer.cpp explorer_state.cpp home_planner.cpp
  PUBLIC_DEPS topex_graph topex_frontier topex_mapping topex_geometry Eigen3::Eigen)
