# voltune_head_pcp: the parallel-coordinates model of the head (axes,
# history, aggregation, brushes, colours, layout geometry). Pure logic, no
# window: the GUI draws what layout() returns.
add_library(voltune_head_pcp STATIC axes.cpp brush.cpp colour.cpp history.cpp model.cpp label_layout.cpp overlay_geometry.cpp density.cpp node_summary.cpp
            plot_summary.cpp synthetic.cpp)
target_include_directories(voltune_head_pcp PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_head_pcp PUBLIC voltune_common PRIVATE voltune_warnings)

# Prints how long layout() takes for a full plot (no assertions: timings are
# figures, never test verdicts).
add_executable(voltune-pcp-bench bench.cpp)
target_link_libraries(voltune-pcp-bench PRIVATE voltune_head_pcp voltune_warnings)

add_executable(voltune-overlay-bench overlay_bench.cpp)
target_link_libraries(voltune-overlay-bench PRIVATE voltune_head_pcp voltune_warnings)
