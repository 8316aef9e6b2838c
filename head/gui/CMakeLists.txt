# The head's GUI (voltune-head gui): GLFW window, Vulkan, Dear ImGui.
#
# voltune_gui_model: the parts without a window (camera control, bookmarks,
# preview assembly, GUI scripts, the non-blocking wall link, the transfer-function
# editor's model, the synthetic wall's simulated nodes), tested in tests/gui.
add_library(voltune_gui_model STATIC camera_control.cpp bookmarks.cpp preview_canvas.cpp gui_script.cpp wall_link.cpp
            tf_editor_model.cpp tf_latency.cpp reference_landing.cpp synthetic_wall.cpp)
target_include_directories(voltune_gui_model PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_gui_model PUBLIC voltune_head_wall voltune_head_pcp voltune_head_study voltune_common
                      PRIVATE voltune_warnings)

# Dear ImGui: Debian's libimgui-dev ships the library and, as sources, the
# GLFW and Vulkan backends. Third-party code: built without voltune_warnings.
pkg_check_modules(IMGUI REQUIRED IMPORTED_TARGET imgui)
find_path(VOLTUNE_IMGUI_BACKEND_SOURCES imgui_impl_vulkan.cpp
          PATHS /usr/share/doc/libimgui-dev/examples/backends NO_DEFAULT_PATH REQUIRED)
find_path(VOLTUNE_IMGUI_BACKEND_HEADERS imgui_impl_vulkan.h
          PATHS /usr/include/imgui/backends NO_DEFAULT_PATH REQUIRED)
find_package(glfw3 3.3 REQUIRED)
add_library(voltune_imgui_backends STATIC
  "${VOLTUNE_IMGUI_BACKEND_SOURCES}/imgui_impl_glfw.cpp"
  "${VOLTUNE_IMGUI_BACKEND_SOURCES}/imgui_impl_vulkan.cpp")
target_include_directories(voltune_imgui_backends SYSTEM PUBLIC "${VOLTUNE_IMGUI_BACKEND_HEADERS}")
target_link_libraries(voltune_imgui_backends PUBLIC PkgConfig::IMGUI glfw Vulkan::Vulkan)

# The window and its loop.
add_library(voltune_head_gui STATIC
  gui_renderer.cpp pcp_view.cpp pcp_density_view.cpp panels.cpp preview_view.cpp gui_app.cpp daemon_watch.cpp gui_command.cpp tf_editor_panel.cpp
  scale_panel.cpp outlier_overlay.cpp wall_plot_panel.cpp budget_panel.cpp)
target_include_directories(voltune_head_gui PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_head_gui PUBLIC voltune_gui_model voltune_gpu_window voltune_imgui_backends CLI11::CLI11
                      PRIVATE voltune_warnings)
