# arena::cli: the options every program shares (--version from the project version, --log-level).
configure_file(version.h.in ${CMAKE_CURRENT_BINARY_DIR}/include/arena/version.h @ONLY)
add_library(arena_cli INTERFACE)
add_library(arena::cli ALIAS arena_cli)
target_include_directories(arena_cli INTERFACE ${CMAKE_CURRENT_SOURCE_DIR}/include ${CMAKE_CURRENT_BINARY_DIR}/include)
target_link_libraries(arena_cli INTERFACE CLI11::CLI11 spdlog::spdlog)
