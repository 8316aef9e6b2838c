# The head, in rooms named like its parts (docs/architecture.md):
#   pcp/    the parallel-coordinates model (pure logic, no window)
#   wall/   the wall session and frame lock, batch runs, the local wall
#   study/  sweeps, Pareto fronts and the frame-budget tuner
#   gui/    the window: GLFW, Vulkan, Dear ImGui
add_subdirectory(pcp)
add_subdirectory(wall)
add_subdirectory(study)
add_subdirectory(gui)

add_executable(voltune-head main.cpp)
target_link_libraries(voltune-head PRIVATE voltune_head_wall voltune_head_pcp voltune_head_study voltune_head_gui
                      voltune_warnings)
