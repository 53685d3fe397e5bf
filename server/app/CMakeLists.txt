add_executable(arena-server arena_server.cpp)
target_link_libraries(arena-server PRIVATE arena::net arena::core arena::cli)
target_compile_definitions(arena-server PRIVATE ARENA_WEB_DIR="${ARENA_WEB_DIR}")
if(ARENA_WITH_RENDER)
  target_link_libraries(arena-server PRIVATE arena::render)
  target_compile_definitions(arena-server PRIVATE ARENA_HAVE_RENDER)
endif()

if(ARENA_WITH_RENDER)
  add_executable(arena-demo arena_demo.cpp)
  target_link_libraries(arena-demo PRIVATE arena::core arena::render arena::cli nlohmann_json::nlohmann_json)
endif()

if(ARENA_BUILD_BENCH)
  add_executable(arena-bench arena_bench.cpp)
  target_link_libraries(arena-bench PRIVATE arena::core arena::cli benchmark::benchmark)
  # the machine's clock and memory latency, recorded beside arena-bench's figures (bench/run)
  add_executable(arena-machine-probe ${PROJECT_SOURCE_DIR}/bench/machine_probe.cpp)
  target_link_libraries(arena-machine-probe PRIVATE arena::cli)
endif()

# child processes that die with their parent: arena-trial's and the integration tests'
add_library(arena_launch child_process.cpp)
add_library(arena::launch ALIAS arena_launch)
target_include_directories(arena_launch PUBLIC ${CMAKE_CURRENT_SOURCE_DIR})

add_executable(arena-trial arena_trial.cpp)
target_link_libraries(arena-trial PRIVATE arena::launch arena::core arena::cli nlohmann_json::nlohmann_json)

if(ARENA_BUILD_BENCH)
  add_executable(arena-net-bench arena_net_bench.cpp)
  target_link_libraries(arena-net-bench PRIVATE arena::launch arena::client arena::core arena::cli
                        nlohmann_json::nlohmann_json)
endif()
