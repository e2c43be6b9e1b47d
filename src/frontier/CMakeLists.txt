topex_add_library(topex_frontier
  SOURCES frontier_points.cpp der_set.cpp point_cloud_ops.cpp
  PUBLIC_DEPS topex_mapping topex_geometry Eigen3::Eigen
  PRIVATE_DEPS topex_pcl)
# The float steps copied from PCL must round as in the PCL library: no fused multiply-adds.
set_source_files_properties(point_cloud_ops.cpp PROPERTIES COMPILE_OPTIONS -ffp-contract=off)
