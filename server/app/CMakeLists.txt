if(ARENA_WITH_RENDER)
  add_executable(arena-demo arena_demo.cpp)
  target_link_libraries(arena-demo PRIVATE arena::core arena::render CLI11::CLI11 nlohmann_json::nlohmann_json)
endif()

if(ARENA_BUILD_BENCH)
  add_executable(arena-bench arena_bench.cpp)
  target_link_libraries(arena-bench PRIVATE arena::core CLI11::CLI11)
endif()
