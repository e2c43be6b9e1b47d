# topexd: the daemon that runs the core in real time behind the rt substrate, with the
# simulator as a sensor source and the MAVLink link to the autopilot.
find_package(nlohmann_json 3 REQUIRED)

# The operator's controls: the command state machine, the COMMAND_LONG mapping and the local
# control socket. A library of its own so that the topex command (ctl) can speak the protocol
# without the pipelines.
topex_add_library(topex_control
  SOURCES operator_control.cpp control_socket.cpp
  PUBLIC_DEPS topex_fc topex_mavlink nlohmann_json::nlohmann_json Eigen3::Eigen
  PRIVATE_DEPS fmt::fmt)

topex_add_library(topex_daemon
  SOURCES daemon_config.cpp carrot.cpp serial_pipeline.cpp graph_replica.cpp staged_pipeline.cpp
    plan_edges.cpp home_route.cpp operator_loop.cpp sim_sensor.cpp network_sensor.cpp recording.cpp replay_source.cpp
    fc_link_thread.cpp checkpoint.cpp
    stats_json.cpp daemon.cpp
  PUBLIC_DEPS topex_config topex_planning topex_sim topex_fc topex_sensors topex_rt topex_control
    nlohmann_json::nlohmann_json
    Eigen3::Eigen
  PRIVATE_DEPS topex_app_lib yaml-cpp fmt::fmt spdlog::spdlog)

add_executable(topexd main.cpp)
target_link_libraries(topexd PRIVATE topex_daemon CLI11::CLI11)
topex_set_warnings(topexd)
# The commands in the docs say build/topexd, beside build/topex.
set_target_properties(topexd PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
