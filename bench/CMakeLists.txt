# Pinned-thread throughput benchmarks (not ctest). Run with taskset -c 0,1.
find_package(benchmark REQUIRED)
find_package(Boost REQUIRED)
find_package(Threads REQUIRED)

add_executable(bench_spsc_ring bench_spsc_ring.cpp)
target_link_libraries(bench_spsc_ring PRIVATE topex_rt Boost::headers benchmark::benchmark
  Threads::Threads)
topex_set_warnings(bench_spsc_ring)

# Single-threaded microbenchmarks of the core on simulated cave scans. Run with taskset -c 0.
add_executable(bench_mapping bench_mapping.cpp)
target_link_libraries(bench_mapping PRIVATE topex_mapping topex_sim topex_octomap
  benchmark::benchmark)
topex_set_warnings(bench_mapping)

# With qhull, the reference hull of tests/geometry, to compare ours against.
add_executable(bench_core bench_core.cpp ${PROJECT_SOURCE_DIR}/tests/geometry/qhull_reference.cpp)
target_include_directories(bench_core PRIVATE ${PROJECT_SOURCE_DIR}/tests/geometry)
target_link_libraries(bench_core PRIVATE topex_planning topex_graph topex_frontier topex_mapping
  topex_sim Qhull::qhull_r benchmark::benchmark)
topex_set_warnings(bench_core)

# The threaded pipelines on a replayed full-rate scan stream, serial and staged side by side.
# Run with taskset -c 0,1.
find_package(nlohmann_json 3 REQUIRED)
add_executable(bench_pipeline bench_pipeline.cpp)
target_link_libraries(bench_pipeline PRIVATE topex_daemon topex_app_lib CLI11::CLI11 fmt::fmt
  nlohmann_json::nlohmann_json)
target_include_directories(bench_pipeline PRIVATE ${PROJECT_SOURCE_DIR}/src/app)
topex_set_warnings(bench_pipeline)

# The staged pipeline's map snapshot (OccupancyMap::copy) against map size. Run with taskset -c 0.
add_executable(bench_map_snapshot bench_map_snapshot.cpp)
target_link_libraries(bench_map_snapshot PRIVATE topex_mapping topex_sim topex_octomap
  benchmark::benchmark)
topex_set_warnings(bench_map_snapshot)
