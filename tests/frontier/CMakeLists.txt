topex_add_test(test_frontier
  SOURCES test_frontier_points.cpp test_der_set.cpp test_der_update.cpp
  DEPS topex_frontier)

# The clustering on the scratch grid against PCL's k-d tree clustering it replaced.
topex_add_test(test_euclidean_clusters SOURCES test_euclidean_clusters.cpp
  DEPS topex_frontier topex_pcl)
target_include_directories(test_euclidean_clusters PRIVATE ${PROJECT_SOURCE_DIR}/src/frontier)

# Its own executable: the allocation counter replaces operator new for everything linked with it.
if(TARGET topex_rt_alloc_counter)
  topex_add_test(test_frontier_scratch_alloc SOURCES test_frontier_scratch_alloc.cpp
    DEPS topex_frontier topex_rt_alloc_counter)
endif()
