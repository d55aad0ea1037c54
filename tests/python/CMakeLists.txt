# The Python module's suites and the examples/ a test engineer would write, under Debian's
# pytest and /usr/bin/python3, with the package built into <build>/python.
set(SKYSTOP_PYTEST /usr/bin/python3 -m pytest -q -p no:cacheprovider)
set(SKYSTOP_PY_ENV "PYTHONPATH=${CMAKE_BINARY_DIR}/python;PYTHONDONTWRITEBYTECODE=1;MPLBACKEND=Agg")
foreach(suite module env dask)
  add_test(NAME python_${suite}
           COMMAND ${SKYSTOP_PYTEST} ${CMAKE_CURRENT_SOURCE_DIR}/test_${suite}.py
           WORKING_DIRECTORY ${CMAKE_CURRENT_SOURCE_DIR})
  set_tests_properties(python_${suite} PROPERTIES ENVIRONMENT "${SKYSTOP_PY_ENV}" TIMEOUT 900)
endforeach()
add_test(NAME python_examples COMMAND ${SKYSTOP_PYTEST} ${SKYSTOP_ROOT}/examples
         WORKING_DIRECTORY ${SKYSTOP_ROOT}/examples)
set_tests_properties(python_examples PROPERTIES ENVIRONMENT "${SKYSTOP_PY_ENV}" TIMEOUT 900)
