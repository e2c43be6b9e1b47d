topex_add_test(test_frontier
  SOURCES test_frontier_points.cpp test_der_set.cpp test_der_update.cpp
  DEPS topex_frontier)

# Its own executable: the allocation counter replaces operator new for everything linked with it.
if(TARGET topex_rt_alloc_counter)
  topex_add_test(test_frontier_scratch_alloc SOURCES test_frontier_scratch_alloc.cpp
    DEPS topex_frontier topex_rt_alloc_counter)
endif()
