# The real-time substrate (ring buffers, clocks, stage threads, latency histograms, deadline
# monitor); depends on nothing of topex. The rings and the histogram are header-only; stage
# threads, the doorbell and the monitor have sources.
find_package(Threads REQUIRED)

# ThreadSanitizer for the rt library and its tests. Meant for a build directory of its own:
#   cmake -S . -B build-rt-tsan -DCMAKE_BUILD_TYPE=RelWithDebInfo -DTOPEX_RT_TSAN=ON
# The flags are PUBLIC so that everything linking topex_rt in that directory is instrumented
# too; uninstrumented atomics on one side of a race would produce false reports.
option(TOPEX_RT_TSAN "Build topex_rt and test_rt with -fsanitize=thread" OFF)

add_library(topex_rt STATIC
  src/async_logger.cpp
  src/deadline_monitor.cpp
  src/doorbell.cpp
  src/stage_thread.cpp)
target_include_directories(topex_rt PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_compile_features(topex_rt PUBLIC cxx_std_20)
target_link_libraries(topex_rt PUBLIC Threads::Threads spdlog::spdlog)
topex_set_warnings(topex_rt)
if(TOPEX_RT_TSAN)
  target_compile_options(topex_rt PUBLIC -fsanitize=thread -fno-omit-frame-pointer)
  target_link_options(topex_rt PUBLIC -fsanitize=thread)
endif()

# Replaces global operator new/delete to count allocations per thread. For tests and
# benchmarks only: never link it into the daemon or a library.
add_library(topex_rt_alloc_counter STATIC alloc_counter/alloc_counter.cpp)
target_include_directories(topex_rt_alloc_counter PUBLIC
  ${CMAKE_CURRENT_SOURCE_DIR}/alloc_counter/include)
target_compile_features(topex_rt_alloc_counter PUBLIC cxx_std_20)
topex_set_warnings(topex_rt_alloc_counter)
if(TOPEX_RT_TSAN)
  target_compile_options(topex_rt_alloc_counter PRIVATE -fsanitize=thread -fno-omit-frame-pointer)
endif()
