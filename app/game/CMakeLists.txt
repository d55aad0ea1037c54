# skystop_game: the interactive game's logic (input devices and scripts, the game flow, the
# HUD, training sessions and replays). It lives in app/ because it reads real devices and
# the wall clock's session stamps; the tests in tests/game link it directly.
add_library(skystop_game STATIC input.cpp game.cpp session.cpp debrief.cpp tutorial.cpp gamepad_tool.cpp sound.cpp)
target_include_directories(skystop_game PUBLIC ${SKYSTOP_ROOT})
target_link_libraries(skystop_game PUBLIC skystop_output skystop_report skystop_engine skystop_render SDL2::SDL2
  PRIVATE nlohmann_json::nlohmann_json)
