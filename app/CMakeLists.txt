add_executable(skystop main.cpp io.cpp cmd_run.cpp cmd_bench.cpp cmd_experiment.cpp report.cpp
  video_capture.cpp)
target_include_directories(skystop PRIVATE ${SKYSTOP_ROOT})
target_link_libraries(skystop PRIVATE skystop_engine CLI11::CLI11 Threads::Threads)
if(TARGET skystop_render AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_shot.cpp)
  target_sources(skystop PRIVATE cmd_shot.cpp)
  target_link_libraries(skystop PRIVATE skystop_render)
  target_compile_definitions(skystop PRIVATE SKYSTOP_HAVE_RENDER=1)
endif()
