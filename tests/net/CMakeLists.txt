arena_test(server_test SOURCES server_test.cpp LIBS arena::client arena::launch nlohmann_json::nlohmann_json Threads::Threads LABELS integration SERIAL)
target_include_directories(server_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)

# one test file per unit of server/src/net, against the unit's own (private) header
function(arena_net_test name)
  arena_test(${name} SOURCES ${name}.cpp LIBS arena::net Boost::headers nlohmann_json::nlohmann_json spdlog::spdlog
             LABELS net)
  target_include_directories(${name} PRIVATE ${PROJECT_SOURCE_DIR}/server/src/net ${PROJECT_SOURCE_DIR}/tests/support)
endfunction()
arena_net_test(tick_clock_test)
arena_net_test(lockstep_barrier_test)
arena_net_test(connection_registry_test)
arena_net_test(crumb_relay_test)
arena_net_test(sensor_message_test)
arena_net_test(metrics_writer_test)
arena_test(disruptions_server_test SOURCES disruptions_server_test.cpp LIBS arena::client arena::launch
           nlohmann_json::nlohmann_json Threads::Threads LABELS integration SERIAL)
target_include_directories(disruptions_server_test PRIVATE ${PROJECT_SOURCE_DIR}/tests/support)
