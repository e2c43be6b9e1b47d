topex_add_test(test_peers
  SOURCES test_frontier_planner.cpp test_gb_planner.cpp test_peer_missions.cpp
  DEPS topex_peers topex_mission topex_sim topex_planning topex_mapping topex_config topex_worlds)
