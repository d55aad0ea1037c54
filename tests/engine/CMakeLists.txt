# Engine tests (real Bullet, sensor, observed map; no GL). Two binaries so that ctest -j2
# runs the flight core and the closed loop side by side.
skystop_add_test(engine_tests
  SOURCES flight_test.cpp geometry_test.cpp determinism_test.cpp map_sensor_test.cpp faults_test.cpp plant_test.cpp operator_test.cpp
          trial_state_test.cpp input_text_test.cpp
  LIBS skystop_engine)
# The hull's true clearance against hand-placed geometry, a sampled hull and Bullet's contacts.
skystop_add_test(engine_hull_tests
  SOURCES hull_clearance_test.cpp
  LIBS skystop_engine)
skystop_add_test(engine_closed_loop_tests
  SOURCES closed_loop_test.cpp
  LIBS skystop_engine)
# The `trained` pilot: the operator model flying holds as the trainee guidance teaches.
skystop_add_test(engine_trained_pilot_tests
  SOURCES trained_pilot_test.cpp
  LIBS skystop_engine)
skystop_add_test(engine_safety_net_tests
  SOURCES safety_net_test.cpp
  LIBS skystop_engine)
# Every collision with safety on that `skystop falsify` found before the safety-net fixes
# (two per family, and the one during a fallback stop), replayed as ordinary tests.
target_compile_definitions(engine_safety_net_tests PRIVATE
  SKYSTOP_SAFETY_REGRESSIONS="${CMAKE_SOURCE_DIR}/tests/data/safety_regressions")
# The observed map against a frozen copy of its pre-optimisation self (reference_observed_map.*,
# compiled only here): the same map bit for bit over whole trials and random scans.
skystop_add_test(engine_map_reference_tests
  SOURCES map_reference_test.cpp reference_observed_map.cpp
  LIBS skystop_engine)
