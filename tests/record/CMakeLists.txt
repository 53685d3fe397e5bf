arena_test(recording_test SOURCES recording_test.cpp LIBS arena::record arena::core LABELS record)
