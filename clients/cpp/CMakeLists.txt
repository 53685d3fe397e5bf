# The C++ client library: the base of the paper's controllers and of users' own.
add_library(arena_client src/client.cpp src/crumb_channel.cpp)
add_library(arena::client ALIAS arena_client)
target_include_directories(arena_client PUBLIC include)
target_link_libraries(arena_client PUBLIC arena::protocol)

add_subdirectory(controllers)
