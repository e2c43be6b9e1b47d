topex_add_test(test_mission SOURCES test_mission.cpp DEPS topex_mission topex_planning topex_sim topex_config
  topex_worlds)
