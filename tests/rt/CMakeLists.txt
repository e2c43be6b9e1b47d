# rt tests. The concurrent cases are meant to be run under ThreadSanitizer as well:
#   cmake -S . -B build-rt-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTOPEX_RT_TSAN=ON
#   cmake --build build-rt-tsan -j2 --target test_rt test_rt_alloc
#   build-rt-tsan/tests/rt/test_rt && build-rt-tsan/tests/rt/test_rt_alloc
# TOPEX_RT_TSAN is defined in rt/CMakeLists.txt and instruments topex_rt and its users.
find_package(Threads REQUIRED)
topex_add_test(test_rt
  SOURCES
    test_spsc_ring.cpp
    test_latency_histogram.cpp
    test_clock_doorbell.cpp
    test_stage_thread.cpp
    test_deadline_monitor.cpp
    test_snapshot_pool.cpp
  DEPS topex_rt Threads::Threads)

# Zero-allocation checks: replaces global operator new/delete in this executable only.
topex_add_test(test_rt_alloc
  SOURCES test_alloc.cpp
  DEPS topex_rt topex_rt_alloc_counter Threads::Threads)
