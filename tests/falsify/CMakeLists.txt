# `skystop falsify`: its families and search directly (falsify_tests), and the command end
# to end with the real binary (falsify_cli_tests).
skystop_add_test(falsify_tests SOURCES families_test.cpp LIBS skystop_falsify)
skystop_add_test(falsify_cli_tests SOURCES falsify_cli_test.cpp LIBS nlohmann_json::nlohmann_json)
target_include_directories(falsify_cli_tests PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/../app)
add_dependencies(falsify_cli_tests skystop)
