skystop_add_test(safety_tests
  SOURCES escape_test.cpp limiter_test.cpp monitor_test.cpp
          planner_test.cpp polynomial_test.cpp supervisor_test.cpp
  LIBS skystop_safety)

# The parameter table and its loaders live in the engine (safety/ links Eigen only).
if(TARGET skystop_engine)
  skystop_add_test(param_table_tests SOURCES param_table_test.cpp LIBS skystop_engine)
  target_compile_definitions(param_table_tests PRIVATE SKYSTOP_ROOT_DIR="${SKYSTOP_ROOT}")
endif()
