# skystop_safety: the imminent-collision monitor and safe-stop planner. Pure: Eigen only.
add_library(skystop_safety
  escape.cpp
  limiter.cpp
  local_obstacles.cpp
  monitor.cpp
  polynomial.cpp
  stop_planner.cpp
  supervisor.cpp)
target_include_directories(skystop_safety PUBLIC ${SKYSTOP_ROOT})
target_link_libraries(skystop_safety PUBLIC Eigen3::Eigen)
set_target_properties(skystop_safety PROPERTIES POSITION_INDEPENDENT_CODE ON)
