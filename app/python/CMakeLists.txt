# The Python module (import skystop; docs/python.md): a front end over the same libraries as
# the CLI, built for Debian's /usr/bin/python3 (pybind11 from Debian). The package lands in
# <build>/python/skystop: PYTHONPATH=<build>/python finds it.
set(PYBIND11_FINDPYTHON ON)
if(NOT Python_EXECUTABLE)
  set(Python_EXECUTABLE /usr/bin/python3)
endif()
find_package(Python 3.9 REQUIRED COMPONENTS Interpreter Development.Module)
find_package(pybind11 2.6 CONFIG REQUIRED)

set(SKYSTOP_PYTHON_DIR ${CMAKE_BINARY_DIR}/python/skystop)
pybind11_add_module(skystop_python MODULE NO_EXTRAS module.cpp)
set_target_properties(skystop_python PROPERTIES OUTPUT_NAME _skystop
                      LIBRARY_OUTPUT_DIRECTORY ${SKYSTOP_PYTHON_DIR})
target_include_directories(skystop_python PRIVATE ${SKYSTOP_ROOT})
target_link_libraries(skystop_python PRIVATE skystop_engine skystop_report)
# skystop.experiment() runs the CLI's experiment and report (the same directory, byte for
# byte), locally or on a cluster's workers.
target_compile_definitions(skystop_python PRIVATE SKYSTOP_BINARY_PATH="$<TARGET_FILE:skystop>")
add_dependencies(skystop_python skystop)

# The pure-Python part of the package, copied beside the extension at every build.
file(GLOB SKYSTOP_PY_SOURCES CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/skystop/*.py)
foreach(f ${SKYSTOP_PY_SOURCES})
  get_filename_component(n ${f} NAME)
  add_custom_command(OUTPUT ${SKYSTOP_PYTHON_DIR}/${n}
                     COMMAND ${CMAKE_COMMAND} -E copy_if_different ${f} ${SKYSTOP_PYTHON_DIR}/${n}
                     DEPENDS ${f})
  list(APPEND SKYSTOP_PY_COPIES ${SKYSTOP_PYTHON_DIR}/${n})
endforeach()
add_custom_target(skystop_python_files ALL DEPENDS ${SKYSTOP_PY_COPIES})
add_dependencies(skystop_python skystop_python_files)
