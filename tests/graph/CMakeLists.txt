topex_add_test(test_cylinder_astar SOURCES test_cylinder_astar.cpp DEPS topex_graph)
topex_add_test(test_topological_map
  SOURCES test_topological_graph.cpp test_topological_map_builder.cpp
  DEPS topex_graph)

# Its own executable: the allocation counter replaces operator new for everything linked with it.
if(TARGET topex_rt_alloc_counter)
  topex_add_test(test_graph_scratch_alloc SOURCES test_graph_scratch_alloc.cpp
    DEPS topex_graph topex_rt_alloc_counter)
endif()
