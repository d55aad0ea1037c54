skystop_add_test(safety_tests
  SOURCES escape_test.cpp limiter_test.cpp monitor_test.cpp params_test.cpp
          planner_test.cpp polynomial_test.cpp supervisor_test.cpp
  LIBS skystop_safety)

# The YAML loader lives in the engine (safety/ links Eigen only).
if(TARGET skystop_engine)
  skystop_add_test(safety_config_tests SOURCES safety_config_test.cpp LIBS skystop_engine)
  target_compile_definitions(safety_config_tests PRIVATE SKYSTOP_ROOT_DIR="${SKYSTOP_ROOT}")
endif()
