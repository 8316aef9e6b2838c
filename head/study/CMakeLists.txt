# voltune_head_study: sweeps, Pareto fronts and the frame-budget tuner
# (docs/study.md).
add_library(voltune_head_study STATIC sweep_grid.cpp sweep_views.cpp sweep_data.cpp sweep_progress.cpp
  sweep_wall.cpp sweep_run.cpp sweep_command.cpp pareto.cpp tuner.cpp tune_wall.cpp tune_replay.cpp
  tune_command.cpp)
target_include_directories(voltune_head_study PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_definitions(voltune_head_study PRIVATE VOLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_head_study PUBLIC voltune_head_wall PRIVATE voltune_warnings)
