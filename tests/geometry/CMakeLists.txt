topex_add_test(test_geometry
  SOURCES test_convex_polyhedron.cpp test_gjk_overlap.cpp test_fibonacci_sphere.cpp
    test_polyhedron_set.cpp
  DEPS topex_geometry)

# Our hull against qhull, kept here as the reference only. Its own executable: the allocation
# counter replaces operator new and malloc for everything linked with it.
topex_add_test(test_quickhull SOURCES test_quickhull.cpp qhull_reference.cpp
  DEPS topex_geometry topex_mapping topex_octomap Qhull::qhull_r topex_rt_alloc_counter)
target_include_directories(test_quickhull PRIVATE ${PROJECT_SOURCE_DIR}/tests/mapping)
