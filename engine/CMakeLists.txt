# The world: geometry, loading and ground-truth queries (no physics, no GL).
add_library(skystop_world world.cpp errors.cpp yaml_reader.cpp assets.cpp version.cpp csv.cpp number.cpp text.cpp)
set_source_files_properties(version.cpp PROPERTIES COMPILE_DEFINITIONS
  SKYSTOP_VERSION_STRING="${SKYSTOP_VERSION_STRING}")
target_include_directories(skystop_world PUBLIC ${SKYSTOP_ROOT})
target_link_libraries(skystop_world PUBLIC Eigen3::Eigen yaml-cpp PRIVATE PkgConfig::LIBYAML)

# The simulation: physics, vehicle, control, pilots, sensing, observed map, trials.
add_library(skystop_engine
  vehicle.cpp controller.cpp collision_shapes.cpp physics.cpp hull_clearance.cpp pilots.cpp sensor.cpp
  observed_map.cpp trial.cpp param_table.cpp columns.cpp guidance.cpp)
target_include_directories(skystop_engine PUBLIC ${SKYSTOP_ROOT} ${OCTOMAP_INCLUDE_DIRS})
target_link_libraries(skystop_engine PUBLIC skystop_world skystop_safety PkgConfig::BULLET
  ${OCTOMAP_LIBRARIES} nlohmann_json::nlohmann_json)

if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()
