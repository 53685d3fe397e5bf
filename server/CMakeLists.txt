# arena::rng: the seeded generator, header-only, shared by the core and the controllers
add_library(arena_rng INTERFACE)
add_library(arena::rng ALIAS arena_rng)
target_include_directories(arena_rng INTERFACE include)

# arena::core: map, world, robots, sensors, noise, zones and the task. The only Box2D user.
add_library(arena_core
  src/core/geometry.cpp
  src/core/map.cpp
  src/core/world_file.cpp
  src/core/ranger.cpp
  src/core/world.cpp
  src/core/failures.cpp
  src/core/map_events.cpp
  src/core/worker_pool.cpp
  src/core/free_motion.cpp
  src/core/proximity_mask.cpp
  src/core/sensors/registry.cpp
  src/core/sensors/position.cpp
  src/core/sensors/compass.cpp
  src/core/sensors/odometry.cpp
  src/core/sensors/sonar.cpp
  src/core/sensors/laser.cpp
  src/core/sensors/regions.cpp
  src/core/sensors/landmarks.cpp
  src/core/draw.cpp
  src/core/snapshot.cpp
  src/core/scenes.cpp)
add_library(arena::core ALIAS arena_core)
target_include_directories(arena_core PUBLIC include PRIVATE ${STB_INCLUDE_DIR})
target_link_libraries(arena_core PUBLIC Eigen3::Eigen arena::protocol PRIVATE box2d::box2d yaml-cpp ${STB_LIBRARY}
                      Threads::Threads)

find_package(ZLIB REQUIRED)

# arena::render: pictures and videos of a world, the only OpenCV user
if(ARENA_WITH_RENDER)
  add_library(arena_render src/render/png_canvas.cpp src/render/mjpeg_avi.cpp src/render/png_file.cpp)
  add_library(arena::render ALIAS arena_render)
  target_include_directories(arena_render PUBLIC include PRIVATE ${STB_INCLUDE_DIR})
  # OpenCV's drawing only: its image and video codecs would load ~230 more shared libraries at
  # every start of arena-server (bench/README.md); PNG is written with zlib, MJPG with stb
  target_link_libraries(arena_render PUBLIC arena::core PRIVATE opencv_core opencv_imgproc ${STB_LIBRARY} ZLIB::ZLIB)
endif()

# arena::net: sessions, ticks and the crumb channel over Boost.Asio
add_library(arena_net
  src/net/server.cpp src/net/client_messages.cpp src/net/session.cpp src/net/connection_registry.cpp
  src/net/lockstep_barrier.cpp src/net/tick_clock.cpp src/net/crumb_relay.cpp src/net/sensor_message.cpp
  src/net/metrics_writer.cpp src/net/radio_model.cpp
  src/net/realtime_radio.cpp src/net/viewer_hub.cpp)
add_library(arena::net ALIAS arena_net)
target_include_directories(arena_net PUBLIC include)
target_link_libraries(arena_net PUBLIC arena::core arena::protocol PRIVATE arena::viewer arena::record Boost::headers
                      spdlog::spdlog nlohmann_json::nlohmann_json Threads::Threads)

# arena::record: recordings of runs (docs/recording.md), written by the server, read by arena-replay
add_library(arena_record src/record/recording_format.cpp src/record/recording_writer.cpp
            src/record/recording_reader.cpp)
add_library(arena::record ALIAS arena_record)
target_include_directories(arena_record PUBLIC include)
target_link_libraries(arena_record PUBLIC arena::core PRIVATE ZLIB::ZLIB nlohmann_json::nlohmann_json spdlog::spdlog)

# arena::viewer: the browser viewer's HTTP and WebSocket server (Boost.Beast) and its messages
add_library(arena_viewer src/net/viewer_server.cpp src/net/viewer_frame.cpp)
add_library(arena::viewer ALIAS arena_viewer)
target_include_directories(arena_viewer PUBLIC include)
target_link_libraries(arena_viewer PUBLIC arena::core arena::record nlohmann_json::nlohmann_json Boost::headers
                      PRIVATE spdlog::spdlog Threads::Threads)
# where the page's files are; arena-server --viewer-web and arena-replay --web override it
set(ARENA_WEB_DIR ${CMAKE_CURRENT_SOURCE_DIR}/web CACHE PATH "the browser viewer's page files")

add_subdirectory(app)
add_subdirectory(replay)

