# skystop_render: the abstract scene + scene builder (no GL), the one GL 3.3 core renderer,
# its OSMesa (offscreen) and SDL2 (window) hosts, and video capture through ffmpeg.

# GL loader: generated offline by glad (python3-glad) into the build tree, MX mode (one
# function table per context; nothing calls gl* symbols directly).
find_program(SKYSTOP_GLAD_EXECUTABLE glad)
if(NOT SKYSTOP_GLAD_EXECUTABLE)
  message(FATAL_ERROR "skystop_render: the 'glad' loader generator was not found "
                      "(Debian package python3-glad); set SKYSTOP_GLAD_EXECUTABLE")
endif()
set(SKYSTOP_GLAD_DIR ${CMAKE_CURRENT_BINARY_DIR}/glad)
add_custom_command(
  OUTPUT ${SKYSTOP_GLAD_DIR}/src/gl.c ${SKYSTOP_GLAD_DIR}/include/glad/gl.h
  COMMAND ${SKYSTOP_GLAD_EXECUTABLE} --quiet --api gl:core=3.3 --extensions= --reproducible
          --out-path ${SKYSTOP_GLAD_DIR} c --mx
  COMMENT "Generating the OpenGL 3.3 core loader (glad, MX)"
  VERBATIM)
add_library(skystop_glad STATIC ${SKYSTOP_GLAD_DIR}/src/gl.c)
target_include_directories(skystop_glad PUBLIC ${SKYSTOP_GLAD_DIR}/include)
set_target_properties(skystop_glad PROPERTIES POSITION_INDEPENDENT_CODE ON C_STANDARD 99)
target_compile_options(skystop_glad PRIVATE -w)

add_library(skystop_render
  scene.cpp
  scene_builder.cpp
  font.cpp
  image_io.cpp
  gl_renderer.cpp
  osmesa_context.cpp
  offscreen.cpp
  sdl_window.cpp
  video.cpp)
target_include_directories(skystop_render PUBLIC ${SKYSTOP_ROOT})
target_link_libraries(skystop_render
  PUBLIC skystop_world Eigen3::Eigen
  PRIVATE skystop_glad PkgConfig::OSMESA SDL2::SDL2 Threads::Threads)
if(TARGET skystop_safety)
  target_link_libraries(skystop_render PUBLIC skystop_safety)
endif()
# The stb implementations inside are static (STBTT_STATIC / STB_IMAGE_WRITE_STATIC);
# -Wno-missing-field-initializers etc. keep third-party noise out.
set_source_files_properties(font.cpp image_io.cpp PROPERTIES COMPILE_OPTIONS "-Wno-unused-function;-Wno-missing-field-initializers;-Wno-sign-compare")
