# voltune_head_wall: the wall session (ZeroMQ, frame lock), batch sessions,
# the local wall, the lock bench, keys, and their command lines.
find_package(cppzmq REQUIRED)
add_library(voltune_head_wall STATIC session.cpp session_script.cpp run_command.cpp run_control.cpp image.cpp local_wall.cpp
  demo.cpp lock_bench.cpp keygen_command.cpp)
target_include_directories(voltune_head_wall PUBLIC "${PROJECT_SOURCE_DIR}")
target_compile_definitions(voltune_head_wall PRIVATE VOLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_head_wall PUBLIC voltune_common voltune_net voltune_head_pcp cppzmq CLI11::CLI11 PRIVATE voltune_warnings)
