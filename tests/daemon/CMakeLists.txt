find_package(nlohmann_json 3 REQUIRED)

topex_add_test(test_daemon_config SOURCES test_daemon_config.cpp DEPS topex_daemon)
topex_add_test(test_daemon_carrot SOURCES test_carrot.cpp DEPS topex_daemon)

# End-to-end runs of the built binary; the test plays the autopilot on loopback.
topex_add_test(test_daemon_run SOURCES test_daemon_run.cpp
  DEPS topex_fc topex_mavlink nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(test_daemon_run PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>")
add_dependencies(test_daemon_run topexd)
