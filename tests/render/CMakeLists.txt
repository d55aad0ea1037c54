# Renderer tests: the scene builder and camera model (no GL), offscreen rendering against
# the camera model and a small golden image, determinism, and video capture (needs ffmpeg
# and ffprobe on PATH). Golden images live in tests/data/render/.
skystop_add_test(render_tests
  SOURCES scene_builder_test.cpp offscreen_test.cpp video_test.cpp sdl_window_test.cpp test_worlds.cpp
          camera_sight_test.cpp hud_layout_test.cpp
  LIBS skystop_render skystop_engine)
target_compile_definitions(render_tests PRIVATE
  SKYSTOP_RENDER_DATA="${SKYSTOP_ROOT}/tests/data/render")
