cmake_minimum_required(VERSION 3.22)
project(skystop VERSION 0.1.0 LANGUAGES C CXX)

# skystop: a quadrotor teleoperation simulator built around an imminent-collision
# monitor with safe stopping interventions. Every dependency is a Debian package.

set(CMAKE_CXX_STANDARD 17)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE AND NOT CMAKE_CONFIGURATION_TYPES)
  set(CMAKE_BUILD_TYPE Release CACHE STRING "Build type" FORCE)
endif()
set(CMAKE_RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/bin)
# The libraries link into the executable and into the Python module (app/python), a shared
# object: position-independent code, without interposition so that code generation stays as
# it was (Debian's default PIE).
set(CMAKE_POSITION_INDEPENDENT_CODE ON)
add_compile_options(-fno-semantic-interposition)

option(SKYSTOP_BUILD_TESTS "Build the test suite" ON)
option(SKYSTOP_BUILD_BENCHMARKS "Build the Google Benchmark suite" ON)
# The Python module (app/python, `import skystop`); scripts/sanitize builds without it (an
# instrumented extension cannot load into an uninstrumented interpreter).
option(SKYSTOP_BUILD_PYTHON "Build the Python module" ON)
# scripts/sanitize: the whole suite under AddressSanitizer + UndefinedBehaviorSanitizer, and
# the libFuzzer harnesses of tests/fuzz (clang), in a build of its own.
option(SKYSTOP_SANITIZE "Build with -fsanitize=address,undefined" OFF)
option(SKYSTOP_FUZZ "Build the libFuzzer harnesses (clang; implies instrumented code)" OFF)

find_package(PkgConfig REQUIRED)
find_package(Eigen3 3.3 REQUIRED NO_MODULE)
find_package(yaml-cpp REQUIRED)
find_package(nlohmann_json 3 REQUIRED)
find_package(CLI11 REQUIRED)
find_package(octomap REQUIRED)
find_package(SDL2 REQUIRED)
find_package(Threads REQUIRED)
# Debian's BulletConfig.cmake is broken (relative include dir, a missing library): use
# pkg-config, and the double-precision build so that the physics runs in double like the rest.
pkg_check_modules(BULLET REQUIRED IMPORTED_TARGET bullet-float64)
pkg_check_modules(OSMESA REQUIRED IMPORTED_TARGET osmesa)
# libyaml checks every YAML text before yaml-cpp reads it (engine/yaml_reader.cpp).
pkg_check_modules(LIBYAML REQUIRED IMPORTED_TARGET yaml-0.1)

# Warnings are a gate: scripts/bootstrap and scripts/sanitize (what the README and CI run)
# build with SKYSTOP_WERROR=ON, so a warning fails the build.
option(SKYSTOP_WERROR "Treat compiler warnings as errors" OFF)
add_compile_options(-Wall -Wextra -Wpedantic)
if(SKYSTOP_WERROR)
  add_compile_options(-Werror)
endif()
if(SKYSTOP_SANITIZE)
  add_compile_options(-fsanitize=address,undefined -fno-sanitize-recover=undefined -fno-omit-frame-pointer)
  add_link_options(-fsanitize=address,undefined)
endif()
if(SKYSTOP_FUZZ)
  if(NOT CMAKE_CXX_COMPILER_ID MATCHES "Clang")
    message(FATAL_ERROR "SKYSTOP_FUZZ needs clang (libFuzzer): CXX=clang++ CC=clang")
  endif()
  add_compile_options(-fsanitize=fuzzer-no-link)
endif()

# The version `skystop --version` prints and sessions record: the project's, with the git
# revision at configure time (only engine/version.cpp sees it, so a new revision rebuilds one file).
execute_process(COMMAND git describe --always --dirty --abbrev=10
                WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR}
                OUTPUT_VARIABLE SKYSTOP_GIT_REVISION OUTPUT_STRIP_TRAILING_WHITESPACE
                ERROR_QUIET)
if(NOT SKYSTOP_GIT_REVISION)
  set(SKYSTOP_GIT_REVISION "unknown revision")
endif()
set(SKYSTOP_VERSION_STRING "${PROJECT_VERSION} (${SKYSTOP_GIT_REVISION})")

# All project includes are rooted at the source tree: #include "engine/world.h".
set(SKYSTOP_ROOT ${CMAKE_CURRENT_SOURCE_DIR})
add_compile_definitions(SKYSTOP_ASSETS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/assets"
                        SKYSTOP_WORLDS_DIR="${CMAKE_CURRENT_SOURCE_DIR}/worlds")

add_subdirectory(safety)
add_subdirectory(engine)
add_subdirectory(app)

if(SKYSTOP_BUILD_TESTS)
  enable_testing()
  add_subdirectory(tests)
endif()
