# World files (meshes, point clouds, OctoMap maps) turned into ground-truth voxel worlds.
find_package(assimp REQUIRED)
topex_add_library(topex_worlds
  SOURCES world_file.cpp world_sources.cpp file_headers.cpp voxelize.cpp world_spec.cpp
  PUBLIC_DEPS topex_sim Eigen3::Eigen
  PRIVATE_DEPS assimp::assimp topex_pcl topex_octomap yaml-cpp)
