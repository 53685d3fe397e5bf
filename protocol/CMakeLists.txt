# arena::protocol: message types and the codec. Bytes in, structs out; no sockets, no Box2D.
add_library(arena_protocol STATIC
  src/codec.cpp
  src/crumbs.cpp
  src/framer.cpp
  src/json.cpp
)
add_library(arena::protocol ALIAS arena_protocol)
target_include_directories(arena_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
target_link_libraries(arena_protocol PRIVATE nlohmann_json::nlohmann_json)
target_compile_features(arena_protocol PUBLIC cxx_std_20)
set_target_properties(arena_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)
