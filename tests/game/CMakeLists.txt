# The interactive game (app/game): real SDL input through the virtual joystick, a scripted
# game in an offscreen SDL window, sessions, replays and the play/replay/sessions commands.
skystop_add_test(game_tests
  SOURCES input_test.cpp flow_test.cpp guidance_test.cpp sessions_cli_test.cpp sound_test.cpp picture_test.cpp
          debrief_test.cpp tutorial_test.cpp
  LIBS skystop_engine skystop_render skystop_game)
add_dependencies(game_tests skystop)
