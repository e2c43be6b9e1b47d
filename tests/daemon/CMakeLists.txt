find_package(nlohmann_json 3 REQUIRED)

topex_add_test(test_daemon_config SOURCES test_daemon_config.cpp DEPS topex_daemon)
topex_add_test(test_daemon_carrot SOURCES test_carrot.cpp DEPS topex_daemon)
topex_add_test(test_daemon_serial_pipeline SOURCES test_serial_pipeline.cpp DEPS topex_daemon)

# End-to-end runs of the built binary; the test plays the autopilot on loopback.
topex_add_test(test_daemon_run SERIAL SOURCES test_daemon_run.cpp
  DEPS topex_fc topex_mavlink nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(test_daemon_run PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>")
add_dependencies(test_daemon_run topexd)

# The same run against node-mavlink as the autopilot; skips itself without node or node_modules.
find_program(TOPEX_NODE_EXECUTABLE node)
if(NOT TOPEX_NODE_EXECUTABLE)
  set(TOPEX_NODE_EXECUTABLE "")
endif()
topex_add_test(test_daemon_node_peer SERIAL SOURCES test_daemon_node_peer.cpp
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_daemon_node_peer PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>"
  TOPEX_NODE_EXECUTABLE="${TOPEX_NODE_EXECUTABLE}")
add_dependencies(test_daemon_node_peer topexd)

topex_add_test(test_daemon_graph_replica SOURCES test_graph_replica.cpp DEPS topex_daemon)
# The staged pipeline in-process; real threads, timing-insensitive checks.
topex_add_test(test_daemon_staged_pipeline SOURCES test_staged_pipeline.cpp DEPS topex_daemon)

# Hardware in the loop: the built topex sim --serve plays the drone for the built topexd.
topex_add_test(test_daemon_hil SERIAL SOURCES test_daemon_hil.cpp
  DEPS topex_fc topex_mavlink nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(test_daemon_hil PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>"
  TOPEX_BINARY="$<TARGET_FILE:topex>")
add_dependencies(test_daemon_hil topexd topex)
# The network sensor thread on loopback, fed by the protocol encoders and the VLP-16 emulator.
topex_add_test(test_daemon_network_sensor SOURCES test_network_sensor.cpp DEPS topex_daemon topex_hil)
# The operator's controls: the command state machine, COMMAND_LONG and COMMAND_ACK.
topex_add_test(test_daemon_operator_control SOURCES test_daemon_operator_control.cpp
  DEPS topex_control)
# The control socket on a real Unix socket in a temporary directory.
topex_add_test(test_daemon_control_socket SOURCES test_daemon_control_socket.cpp
  DEPS topex_control)

# MAVLink signing end to end against node-mavlink (the node runs skip without node).
topex_add_test(test_daemon_fc_signing SERIAL SOURCES test_daemon_fc_signing.cpp
  DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_daemon_fc_signing PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>"
  TOPEX_NODE_EXECUTABLE="${TOPEX_NODE_EXECUTABLE}")
add_dependencies(test_daemon_fc_signing topexd)
topex_add_test(test_daemon_fc_config SOURCES test_daemon_fc_config.cpp DEPS topex_daemon)
# Pose and autopilot loss end to end: this test plays an autopilot that goes quiet.
topex_add_test(test_daemon_fc_hold SERIAL SOURCES test_daemon_fc_hold.cpp
  DEPS topex_fc topex_mavlink nlohmann_json::nlohmann_json)
target_compile_definitions(test_daemon_fc_hold PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>")
add_dependencies(test_daemon_fc_hold topexd)
# The link thread in-process on loopback: what takePose hands on.
topex_add_test(test_daemon_fc_link_thread SOURCES test_daemon_fc_link_thread.cpp DEPS topex_daemon)
# The operator's controls on the running daemon: topex ctl and a ground station's COMMAND_LONG.
topex_add_test(test_daemon_operator_run SERIAL SOURCES test_daemon_operator_run.cpp
  DEPS topex_fc topex_mavlink nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(test_daemon_operator_run PRIVATE
  TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>" TOPEX_BINARY="$<TARGET_FILE:topex>")
add_dependencies(test_daemon_operator_run topexd topex)
# Garbage floods on every port the running daemon listens on, while it flies (RELIABILITY.md).
topex_add_test(test_daemon_flood SERIAL SOURCES test_daemon_flood.cpp garbage.cpp
  DEPS topex_fc topex_mavlink topex_sensors nlohmann_json::nlohmann_json Eigen3::Eigen)
target_compile_definitions(test_daemon_flood PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>"
  TOPEX_BINARY="$<TARGET_FILE:topex>")
add_dependencies(test_daemon_flood topexd topex)
# Every core kept busy by other processes while the daemon flies the simulator (RELIABILITY.md).
topex_add_test(test_daemon_overload SERIAL SOURCES test_daemon_overload.cpp
  DEPS topex_fc topex_mavlink nlohmann_json::nlohmann_json)
target_compile_definitions(test_daemon_overload PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>")
add_dependencies(test_daemon_overload topexd)
# Checkpoint and resume: the daemon killed with SIGKILL resumes from its state folder.
topex_add_test(test_daemon_checkpoint SERIAL SOURCES test_daemon_checkpoint.cpp
  DEPS topex_config topex_planning nlohmann_json::nlohmann_json)
target_compile_definitions(test_daemon_checkpoint PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>")
add_dependencies(test_daemon_checkpoint topexd)
# Checkpoints in-process: the pipelines' snapshots and restore, the writer thread, loading.
topex_add_test(test_daemon_pipeline_checkpoint SOURCES test_pipeline_checkpoint.cpp DEPS topex_daemon)
# Memory flat in steady state: every scan through the pipeline, the map no longer growing.
topex_add_test(test_daemon_soak SERIAL SOURCES test_daemon_soak.cpp DEPS nlohmann_json::nlohmann_json)
target_compile_definitions(test_daemon_soak PRIVATE TOPEX_DAEMON_BINARY="$<TARGET_FILE:topexd>")
add_dependencies(test_daemon_soak topexd)
# Stage threads allocate nothing in steady state (STYLE.md rule 7): the counting operator new of
# topex_rt_alloc_counter replaces the global one in this executable only.
topex_add_test(test_daemon_alloc_steady_state SERIAL SOURCES test_alloc_steady_state.cpp
  DEPS topex_daemon topex_rt_alloc_counter)
