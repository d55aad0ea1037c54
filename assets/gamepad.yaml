# Gamepad settings for `skystop play` (app/game/input.h). Mode 2: the left stick climbs
# (vertical) and yaws (horizontal); the right stick flies forward (vertical) and sideways
# (horizontal). Axis names are SDL GameController names (leftx, lefty, rightx, righty,
# lefttrigger, righttrigger); a leading '-' inverts (SDL's y axes grow downwards, and a
# push to the right means "left" negative and yaw negative).
preset: mode2    # the stick layout the axes start from: mode2, or mode1 (left stick forward
                 # and yaw, right stick climb and sideways); `axes` below overrides it
deadzone: 0.08   # fraction of full travel ignored around the centre (0..0.9), every axis's default
expo: 0.35       # 0 linear .. 1 cubic: out = (1 - expo) x + expo x^3, after the dead zone
# Each axis: an SDL axis name ('-' inverts), or a map with its own calibration, e.g.
#   forward: {stick: righty, invert: true, deadzone: 0.05, expo: 0.5, centre: 0.02, travel: 0.93}
# centre: the reading at rest; travel: the reading at full deflection past it (0.2..1).
# `skystop gamepad --calibrate --write FILE` measures them and writes such a file.
axes:
  forward: -righty
  left: -rightx
  up: -lefty
  yaw: -leftx
# SDL GameController button names: a b x y back guide start leftstick rightstick
# leftshoulder rightshoulder dpup dpdown dpleft dpright.
buttons:
  camera: y
  pause: start
  restart: back
  safety: x
  confirm: a
  cancel: b
  next: rightshoulder
  menu_up: dpup
  menu_down: dpdown
  menu_left: dpleft
  menu_right: dpright
  rewind: leftshoulder   # after a collision: back 3 s, then fly on
  legend: rightstick     # show or hide the legend of the safety overlay (key L)
  save_video: leftstick  # on the result screen: save the flight as a video (key V)
  # mute: guide          # sound on and off (key M); no button by default
  # skip_tutorial: guide # skip the first-flight tutorial (key K; B skips it there too)
# Optional: a gamecontrollerdb.txt to load with SDL_GameControllerAddMappingsFromFile
# (relative to this file). SDL also reads the SDL_GAMECONTROLLERCONFIG variable itself.
# mappings: gamecontrollerdb.txt
