include(constants.cmake)

# arena::protocol: message types and the codec. Bytes in, structs out; no sockets, no Box2D.
add_library(arena_protocol STATIC
  src/codec.cpp
  src/crumb_mac.cpp
  src/crumbs.cpp
  src/framer.cpp
  src/json.cpp
  src/shared_link.cpp
)
add_library(arena::protocol ALIAS arena_protocol)
target_include_directories(arena_protocol PUBLIC ${CMAKE_CURRENT_SOURCE_DIR}/include)
find_package(simdjson REQUIRED)
find_package(OpenSSL REQUIRED)
target_link_libraries(arena_protocol PUBLIC arena::constants)
target_link_libraries(arena_protocol PRIVATE nlohmann_json::nlohmann_json simdjson::simdjson OpenSSL::Crypto)
target_compile_features(arena_protocol PUBLIC cxx_std_20)
set_target_properties(arena_protocol PROPERTIES POSITION_INDEPENDENT_CODE ON)

# the JSON benchmark (bench/json_bench.cpp): the codec against nlohmann-json and simdjson
if(ARENA_BUILD_BENCH)
  find_package(benchmark REQUIRED)
  add_executable(arena-json-bench ${PROJECT_SOURCE_DIR}/bench/json_bench.cpp)
  target_include_directories(arena-json-bench PRIVATE ${CMAKE_CURRENT_SOURCE_DIR}/src)
  target_link_libraries(arena-json-bench PRIVATE arena::protocol nlohmann_json::nlohmann_json simdjson::simdjson
                                                 benchmark::benchmark)
endif()
