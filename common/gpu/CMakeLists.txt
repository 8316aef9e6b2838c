# The shared Vulkan core of both programs (docs/architecture.md, "The shared
# GPU core"); the rest of common/ stays free of Vulkan and GLFW.
#
# voltune_gpu: instance, device, RAII resource owners, commands, swapchain.
# Headless: no GLFW here, so the ray caster and its tests never load it.
add_library(voltune_gpu STATIC
  check.cpp
  instance.cpp
  device_selection.cpp
  device.cpp
  buffer.cpp
  image.cpp
  commands.cpp
  compute_program.cpp
  timestamps.cpp
  swapchain.cpp
  render_pass.cpp)
target_link_libraries(voltune_gpu PUBLIC voltune_common Vulkan::Vulkan PRIVATE voltune_warnings)

# voltune_gpu_window: the GLFW window and the presenter (a buffer shown in
# it), the add-on of the headless core: linked by the daemon and the head's
# GUI, never initialised headless.
find_package(glfw3 3.3 REQUIRED)
add_library(voltune_gpu_window STATIC window.cpp presenter.cpp)
target_link_libraries(voltune_gpu_window PUBLIC voltune_gpu glfw PRIVATE voltune_warnings)
