topex_add_library(topex_mapping
  SOURCES occupancy_map.cpp coverage_polyhedron.cpp map_snapshots.cpp
  PUBLIC_DEPS topex_geometry Eigen3::Eigen
  PRIVATE_DEPS topex_octomap)
