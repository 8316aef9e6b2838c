# voltune_display: Vulkan device and resource owners and the ray caster,
# headless (no GLFW here). The daemon and the command line link it.
add_library(voltune_display STATIC
  vk/check.cpp
  vk/instance.cpp
  vk/device_selection.cpp
  vk/device.cpp
  vk/buffer.cpp
  vk/image.cpp
  vk/commands.cpp
  vk/compute_program.cpp
  vk/timestamps.cpp
  vk/swapchain.cpp
  shader_variant.cpp
  raycaster.cpp
  occupancy_grid.cpp
  gradient_volume.cpp
  gpu_context.cpp
  frame_record.cpp
  util_sampler.cpp
  gpu_clock.cpp
  reference.cpp)
target_include_directories(voltune_display PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_display PUBLIC voltune_common voltune_shaders Vulkan::Vulkan ${CMAKE_DL_LIBS} PRIVATE voltune_warnings)

# Window presentation (GLFW): linked by the daemon, never initialised headless.
find_package(glfw3 3.3 REQUIRED)
add_library(voltune_present STATIC present/window.cpp present/presenter.cpp)
target_link_libraries(voltune_present PUBLIC voltune_display glfw PRIVATE voltune_warnings)

find_package(cppzmq REQUIRED)
add_library(voltune_daemon STATIC daemon.cpp)
target_link_libraries(voltune_daemon PUBLIC voltune_present voltune_net cppzmq PRIVATE voltune_warnings)

add_executable(voltune-display main.cpp render_command.cpp bench_command.cpp serve_command.cpp
               export_volume_command.cpp compare_command.cpp)
target_link_libraries(voltune-display PRIVATE voltune_daemon CLI11::CLI11 voltune_warnings)
