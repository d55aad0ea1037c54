add_subdirectory(game)
# The output layer every command writes through (locks, staging, checked copies).
add_library(skystop_output STATIC output.cpp)
target_include_directories(skystop_output PUBLIC ${SKYSTOP_ROOT})
target_link_libraries(skystop_output PUBLIC skystop_engine)

# The experiment directory's reading, checking and report, the output helpers and the
# campaign helpers: a library so that the fuzz harnesses reach the same code.
add_library(skystop_report STATIC report.cpp figures.cpp io.cpp campaign.cpp sweep.cpp)
target_include_directories(skystop_report PUBLIC ${SKYSTOP_ROOT})
target_link_libraries(skystop_report PUBLIC skystop_output skystop_engine CLI11::CLI11 Threads::Threads)

# The falsification campaign's generators and search, and the reading and report of its
# directories (cases.csv, falsify.json): a library so that tests and the fuzz harnesses
# reach the families and the merge's checks directly.
add_library(skystop_falsify STATIC falsify/families.cpp falsify/search.cpp falsify/report.cpp)
target_include_directories(skystop_falsify PUBLIC ${SKYSTOP_ROOT})
target_link_libraries(skystop_falsify PUBLIC skystop_engine skystop_report)

add_executable(skystop main.cpp cmd_run.cpp cmd_bench.cpp cmd_experiment.cpp
  video_capture.cpp cmd_shot.cpp
  cmd_play.cpp cmd_gamepad.cpp
  cmd_sessions.cpp
  cmd_falsify.cpp cmd_params.cpp)
target_include_directories(skystop PRIVATE ${SKYSTOP_ROOT})
target_link_libraries(skystop PRIVATE skystop_engine skystop_report skystop_falsify skystop_render CLI11::CLI11 Threads::Threads)
target_link_libraries(skystop PRIVATE skystop_game)
if(SKYSTOP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
