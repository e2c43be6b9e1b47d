topex_add_test(test_config SOURCES test_config.cpp DEPS topex_config)
add_test(NAME app_cli COMMAND bash ${CMAKE_CURRENT_SOURCE_DIR}/cli_test.sh $<TARGET_FILE:topex>
         ${CMAKE_CURRENT_BINARY_DIR}/cli_runs)
set_tests_properties(app_cli PROPERTIES TIMEOUT 900)
topex_add_test(test_bench_report SOURCES test_bench_report.cpp DEPS topex_app_lib)
# topex ctl against a control socket served in-process, and the built binary's exit codes.
topex_add_test(test_ctl SOURCES test_ctl.cpp DEPS topex_app_lib)
target_compile_definitions(test_ctl PRIVATE TOPEX_BINARY="$<TARGET_FILE:topex>")
add_dependencies(test_ctl topex)
