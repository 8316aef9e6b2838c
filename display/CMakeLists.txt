# voltune_display: the ray caster and what it derives on the host, headless
# (no GLFW here), on the shared Vulkan core (common/gpu). The daemon and the
# command line link it.
add_library(voltune_display STATIC
  shader_variant.cpp
  raycaster.cpp
  occupancy_grid.cpp
  gradient_volume.cpp
  gpu_context.cpp
  frame_record.cpp
  util_sampler.cpp
  gpu_clock.cpp
  reference.cpp
  background_reference.cpp)
target_include_directories(voltune_display PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_display PUBLIC voltune_gpu voltune_common voltune_shaders ${CMAKE_DL_LIBS}
                      PRIVATE voltune_warnings)

find_package(cppzmq REQUIRED)
add_library(voltune_daemon STATIC daemon.cpp join_watch.cpp connection_monitor.cpp daemon_token.cpp)
target_link_libraries(voltune_daemon PUBLIC voltune_display voltune_gpu_window voltune_net cppzmq PRIVATE voltune_warnings)

add_executable(voltune-display main.cpp render_command.cpp bench_command.cpp refine_bench_command.cpp serve_command.cpp
               export_volume_command.cpp compare_command.cpp export_tf_command.cpp)
target_link_libraries(voltune-display PRIVATE voltune_daemon CLI11::CLI11 voltune_warnings)
