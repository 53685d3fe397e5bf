arena_test(trial_test SOURCES trial_test.cpp LIBS arena::launch nlohmann_json::nlohmann_json LABELS integration)
target_include_directories(trial_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
