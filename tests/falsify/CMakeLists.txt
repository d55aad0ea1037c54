# `skystop falsify`: its families and search directly (falsify_tests).
skystop_add_test(falsify_tests SOURCES families_test.cpp LIBS skystop_falsify)
