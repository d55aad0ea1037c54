find_package(GTest REQUIRED)
include(GoogleTest)

# skystop_add_test(NAME SOURCES a.cpp b.cpp LIBS lib1 lib2): one GoogleTest binary, its
# tests registered with CTest. Test data lives in tests/data, found via SKYSTOP_TEST_DATA.
function(skystop_add_test name)
  cmake_parse_arguments(T "" "" "SOURCES;LIBS" ${ARGN})
  add_executable(${name} ${T_SOURCES})
  target_link_libraries(${name} PRIVATE ${T_LIBS} GTest::gtest GTest::gtest_main)
  target_compile_definitions(${name} PRIVATE
    SKYSTOP_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data"
    SKYSTOP_BINARY="$<TARGET_FILE:skystop>"
    SKYSTOP_CONTRACT_DIR="${SKYSTOP_ROOT}/../shared/contract")
  set_target_properties(${name} PROPERTIES RUNTIME_OUTPUT_DIRECTORY ${CMAKE_BINARY_DIR}/tests)
  gtest_discover_tests(${name} DISCOVERY_TIMEOUT 60 PROPERTIES TIMEOUT 300)
endfunction()

# The documents: links, pointers from the code, the README's commands (no library needed).
skystop_add_test(docs_tests SOURCES docs_test.cpp)
target_compile_definitions(docs_tests PRIVATE SKYSTOP_ROOT_DIR="${SKYSTOP_ROOT}")

foreach(dir safety engine app game falsify)
  if(EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/${dir}/CMakeLists.txt)
    add_subdirectory(${dir})
  endif()
endforeach()
if(SKYSTOP_BUILD_PYTHON)
  add_subdirectory(python)
endif()
if(TARGET skystop_render AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/render/CMakeLists.txt)
  add_subdirectory(render)
endif()

# The fuzz harnesses' regression inputs run as an ordinary test in every build; the fuzz
# targets themselves need clang (SKYSTOP_FUZZ).
if(TARGET skystop_game AND TARGET skystop_report AND TARGET skystop_falsify)
  if(SKYSTOP_FUZZ)
    add_subdirectory(fuzz)
  else()
    add_library(skystop_fuzz_harnesses STATIC fuzz/harnesses.cpp)
    target_include_directories(skystop_fuzz_harnesses PUBLIC ${SKYSTOP_ROOT})
    target_link_libraries(skystop_fuzz_harnesses PUBLIC skystop_engine skystop_report skystop_falsify skystop_game)
  endif()
  skystop_add_test(fuzz_regression_tests SOURCES fuzz/regressions_test.cpp LIBS skystop_fuzz_harnesses)
  target_compile_definitions(fuzz_regression_tests PRIVATE
    SKYSTOP_FUZZ_REGRESSIONS="${CMAKE_CURRENT_SOURCE_DIR}/fuzz/regressions")
endif()

if(SKYSTOP_BUILD_BENCHMARKS AND EXISTS ${CMAKE_CURRENT_SOURCE_DIR}/bench/CMakeLists.txt)
  add_subdirectory(bench)
endif()
