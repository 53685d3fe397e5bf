arena_test(server_test SOURCES server_test.cpp LIBS arena::client arena::launch nlohmann_json::nlohmann_json Threads::Threads LABELS integration SERIAL)
target_include_directories(server_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
