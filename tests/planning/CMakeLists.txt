topex_add_test(test_planners
  SOURCES test_local_planner.cpp test_global_planner.cpp test_goal_planner.cpp test_fan_weave.cpp
    test_nearest_frontier.cpp
  DEPS topex_planning)
# Return home over the topological graph: a built split room, and after a lock-step run.
topex_add_test(test_home_planner SOURCES test_home_planner.cpp
  DEPS topex_planning topex_mission topex_sim)
# The checkpoint format: round trip, an exact continuation, and refused damage.
topex_add_test(test_explorer_state SOURCES test_explorer_state.cpp
  DEPS topex_planning topex_mission topex_sim)
# The planning period's due test under jittered scan stamps.
topex_add_test(test_planning_due SOURCES test_planning_due.cpp DEPS topex_planning)
