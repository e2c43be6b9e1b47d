topex_add_library(topex_geometry
  SOURCES convex_polyhedron.cpp flat_hull.cpp gjk.cpp fibonacci_sphere.cpp polyhedron_set.cpp
    quickhull.cpp
  PUBLIC_DEPS Eigen3::Eigen)
