topex_add_test(test_mapping
  SOURCES test_occupancy_map.cpp test_coverage_polyhedron.cpp
  DEPS topex_mapping topex_octomap)
# The map's snapshot buffers; its own executable because the allocation counter replaces
# operator new for everything linked with it.
topex_add_test(test_mapping_snapshots SOURCES test_map_snapshots.cpp
  DEPS topex_mapping topex_octomap topex_rt topex_rt_alloc_counter)
