arena_test(trial_test SOURCES trial_test.cpp LIBS arena::launch nlohmann_json::nlohmann_json LABELS integration)
target_include_directories(trial_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
if(ARENA_WITH_RENDER)
  target_compile_definitions(trial_test PRIVATE ARENA_HAVE_RENDER)
endif()

arena_test(programs_test SOURCES programs_test.cpp LIBS arena::launch arena::cli nlohmann_json::nlohmann_json
           LABELS integration)
target_include_directories(programs_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
if(ARENA_WITH_RENDER)
  target_compile_definitions(programs_test PRIVATE ARENA_HAVE_RENDER)
endif()
if(ARENA_BUILD_BENCH)
  target_compile_definitions(programs_test PRIVATE ARENA_HAVE_BENCH)
endif()

arena_test(disruptions_trial_test SOURCES disruptions_trial_test.cpp LIBS arena::launch nlohmann_json::nlohmann_json
           LABELS integration)
target_include_directories(disruptions_trial_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
