arena_test(behaviours_test SOURCES behaviours_test.cpp LIBS arena::controllers LABELS controllers)
arena_test(crumbs_test SOURCES crumbs_test.cpp LIBS arena::controllers LABELS controllers)
arena_test(controller_test SOURCES controller_test.cpp LIBS arena::controllers LABELS controllers)
