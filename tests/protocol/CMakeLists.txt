# codec tests run on plain bytes; internals (src/json.h) are reachable for the parser tests
set(ARENA_PROTOCOL_INTERNALS ${PROJECT_SOURCE_DIR}/protocol/src)

arena_test(protocol_codec_test SOURCES codec_test.cpp
  LIBS arena::protocol nlohmann_json::nlohmann_json LABELS protocol)
target_include_directories(protocol_codec_test PRIVATE ${ARENA_PROTOCOL_INTERNALS})

arena_test(protocol_json_test SOURCES json_test.cpp
  LIBS arena::protocol nlohmann_json::nlohmann_json LABELS protocol)
target_include_directories(protocol_json_test PRIVATE ${ARENA_PROTOCOL_INTERNALS})

arena_test(protocol_crumbs_test SOURCES crumbs_test.cpp
  LIBS arena::protocol nlohmann_json::nlohmann_json LABELS protocol)

arena_test(protocol_framer_test SOURCES framer_test.cpp
  LIBS arena::protocol LABELS protocol)

arena_test(protocol_golden_test SOURCES golden_test.cpp
  LIBS arena::protocol nlohmann_json::nlohmann_json LABELS protocol)

arena_test(protocol_shared_link_test SOURCES shared_link_test.cpp
  LIBS arena::protocol LABELS protocol)
