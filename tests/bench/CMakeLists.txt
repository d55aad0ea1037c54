# Google Benchmark suites (not tests: they measure, they do not assert). Figures are in the
# docs/performance.md with the command that made them.
find_package(benchmark REQUIRED)

add_executable(skystop_bench_safety bench_safety.cpp)
target_link_libraries(skystop_bench_safety PRIVATE skystop_safety benchmark::benchmark_main)

add_executable(skystop_bench_map bench_map.cpp)
target_link_libraries(skystop_bench_map PRIVATE skystop_engine benchmark::benchmark_main)

if(TARGET skystop_render AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench_render.cpp)
  add_executable(skystop_bench_render bench_render.cpp)
  target_link_libraries(skystop_bench_render PRIVATE skystop_render benchmark::benchmark)
  target_include_directories(skystop_bench_render PRIVATE ${SKYSTOP_ROOT})
endif()

set_target_properties(skystop_bench_safety skystop_bench_map PROPERTIES
  RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
if(TARGET skystop_bench_render)
  set_target_properties(skystop_bench_render PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bench)
endif()
