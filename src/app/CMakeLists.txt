# The command's pieces as a library, so tests can reach the report and parsing code.
add_library(topex_app_lib STATIC sim_command.cpp bench_command.cpp bench_report.cpp
  run_output.cpp world_catalog.cpp planner_factory.cpp cli_parse.cpp serve_command.cpp
  ctl_command.cpp)
target_include_directories(topex_app_lib PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})
target_link_libraries(topex_app_lib PUBLIC topex_config topex_mission topex_planning topex_sim
  topex_control CLI11::CLI11 fmt::fmt PRIVATE topex_oracle topex_peers topex_worlds topex_hil
  topex_fc TBB::tbb)
target_compile_definitions(topex_app_lib PRIVATE
  TOPEX_CONFIG_DIR="${PROJECT_SOURCE_DIR}/config" TOPEX_SOURCE_DIR_APP="${PROJECT_SOURCE_DIR}")
topex_set_warnings(topex_app_lib)

add_executable(topex main.cpp)
target_link_libraries(topex PRIVATE topex_app_lib)
topex_set_warnings(topex)
# The front door's commands say build/topex.
set_target_properties(topex PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${PROJECT_BINARY_DIR})
