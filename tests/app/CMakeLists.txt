# Tests of the real `skystop` binary: exit codes, messages, --json, --out, --help, and the
# experiment / report commands end to end.
skystop_add_test(app_tests SOURCES cli_test.cpp experiment_test.cpp figures_test.cpp hostile_test.cpp output_test.cpp LIBS nlohmann_json::nlohmann_json skystop_world skystop_report Threads::Threads)
add_dependencies(app_tests skystop)
