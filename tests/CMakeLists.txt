find_package(Catch2 2.13 REQUIRED)
include(Catch)

# Where the shared real scans live (../shared/data beside the checkout).
set(VOLTUNE_SHARED_DATA "${PROJECT_SOURCE_DIR}/../shared/data" CACHE PATH "Shared test data")

add_library(voltune_catch_main STATIC catch_main.cpp)
target_link_libraries(voltune_catch_main PUBLIC Catch2::Catch2)

# What several test programs share (tests/support/): free ports outside the
# local port range, a TCP proxy that can drop what it carries.
add_library(voltune_test_support STATIC support/ports.cpp support/tcp_proxy.cpp)
target_include_directories(voltune_test_support PUBLIC "${PROJECT_SOURCE_DIR}")
target_link_libraries(voltune_test_support PUBLIC voltune_common PRIVATE voltune_warnings)

# Pure CPU tests of common/.
file(GLOB test_common_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/common/*.cpp")
add_executable(test_common ${test_common_sources})
target_link_libraries(test_common PRIVATE voltune_common voltune_catch_main voltune_warnings)
target_compile_definitions(test_common PRIVATE
  VOLTUNE_SHARED_DATA="${VOLTUNE_SHARED_DATA}"
  VOLTUNE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
catch_discover_tests(test_common EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 120)

# Tests of display/ on the Vulkan device (lavapipe in CI), validation layer on.
file(GLOB test_display_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/display/*.cpp")
add_executable(test_display ${test_display_sources})
target_link_libraries(test_display PRIVATE voltune_display voltune_daemon voltune_catch_main voltune_warnings)
target_compile_definitions(test_display PRIVATE VOLTUNE_SHARED_DATA="${VOLTUNE_SHARED_DATA}"
  VOLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
catch_discover_tests(test_display EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 300)

# The commands as a user runs them.
add_test(NAME cli.render COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/render_cli.sh"
         $<TARGET_FILE:voltune-display> "${VOLTUNE_SHARED_DATA}")
set_tests_properties(cli.render PROPERTIES TIMEOUT 300 LABELS cli)
add_test(NAME cli.export-compare COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/export_compare_cli.sh"
         $<TARGET_FILE:voltune-display>)
set_tests_properties(cli.export-compare PROPERTIES TIMEOUT 120 LABELS cli)
add_test(NAME cli.bench COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/bench_cli.sh"
         $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(cli.bench PROPERTIES TIMEOUT 120 LABELS cli)
# scripts/gpu-wall-bench.sh (the whole wall on one GPU, issue 14) on lavapipe at --scale 40.
add_test(NAME cli.gpu-wall-bench COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/gpu_wall_bench_cli.sh"
         "${PROJECT_SOURCE_DIR}" "${PROJECT_BINARY_DIR}")
set_tests_properties(cli.gpu-wall-bench PROPERTIES TIMEOUT 300 LABELS cli)
add_test(NAME cli.export-tf COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/cli/export_tf_cli.sh"
         $<TARGET_FILE:voltune-display>)
set_tests_properties(cli.export-tf PROPERTIES TIMEOUT 120 LABELS cli)

# The float64 CPU oracle (tests/oracle/) and the hard cases compared with it
# on the Vulkan device (tests/robust/, tag [robust]).
file(GLOB oracle_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/oracle/*.cpp")
file(GLOB test_robust_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/robust/*.cpp")
if(oracle_sources AND test_robust_sources)
  add_library(voltune_oracle STATIC ${oracle_sources})
  target_link_libraries(voltune_oracle PUBLIC voltune_common PRIVATE voltune_warnings)
  add_executable(test_robust ${test_robust_sources} display/gpu_fixture.cpp)
  target_link_libraries(test_robust PRIVATE voltune_oracle voltune_display voltune_catch_main voltune_warnings)
  target_compile_definitions(test_robust PRIVATE VOLTUNE_SHARED_DATA="${VOLTUNE_SHARED_DATA}")
  catch_discover_tests(test_robust EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 600)
endif()

# Tests of head/ without a window.
file(GLOB test_head_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/head/*.cpp")
add_executable(test_head ${test_head_sources})
target_link_libraries(test_head PRIVATE voltune_head_pcp voltune_catch_main voltune_warnings)
target_link_libraries(test_head PRIVATE voltune_head_study)  # test_sweep*, test_pareto*, test_tuner*
target_compile_definitions(test_head PRIVATE VOLTUNE_TEST_DATA="${CMAKE_CURRENT_SOURCE_DIR}/data")
catch_discover_tests(test_head EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 120)

# Multi-process tests over loopback: display daemons as child processes and a
# head session in the test (tag [wall]).
file(GLOB test_wall_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/wall/*.cpp")
add_executable(test_wall ${test_wall_sources})
target_link_libraries(test_wall PRIVATE voltune_head_wall voltune_display voltune_test_support voltune_catch_main
                      voltune_warnings)
catch_discover_tests(test_wall EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 300 LABELS wall
                     ENVIRONMENT "VOLTUNE_DISPLAY=$<TARGET_FILE:voltune-display>")

# The sweep and the tuner end to end on a 2-node wall whose daemons the head
# starts (--local); under a minute on lavapipe.
add_test(NAME sweep.e2e COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/sweep/e2e_sweep.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(sweep.e2e PROPERTIES TIMEOUT 300 LABELS "sweep;wall")

# The head's GUI: its parts without a window (tag [gui]), and the window on
# the local wall under Xvfb with lavapipe, screenshot checked (label gui).
file(GLOB test_gui_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/gui/*.cpp")
add_executable(test_gui ${test_gui_sources} wall/fake_peers.cpp)
# voltune_imgui_backends for Dear ImGui itself: test_pcp_labels_imgui measures labels in its font.
target_link_libraries(test_gui PRIVATE voltune_gui_model voltune_imgui_backends voltune_test_support voltune_catch_main
                      voltune_warnings)
catch_discover_tests(test_gui EXTRA_ARGS -w NoTests PROPERTIES TIMEOUT 60 LABELS gui)
add_test(NAME gui.demo COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/gui_demo_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.demo PROPERTIES TIMEOUT 180 LABELS "gui;wall")
# Issue 22: gui --demo whose daemons end (killed mid-run, or at start): the
# scripted run exits 1 at once, naming the node, how it ended and its log.
add_test(NAME gui.daemon-exit COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/daemon_exit_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.daemon-exit PROPERTIES TIMEOUT 200 LABELS "gui;wall")
add_test(NAME gui.tf_editor COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/tf_editor_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.tf_editor PROPERTIES TIMEOUT 200 LABELS "gui;wall")
# Quality after a TF edit: the new TF's reference rendered in the background,
# "reference pending" until it lands, records naming their reference's TF.
add_test(NAME gui.tf_reference COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/tf_reference_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.tf_reference PROPERTIES TIMEOUT 280 LABELS "gui;wall")
add_test(NAME gui.wall_plot COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/wall_plot_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.wall_plot PROPERTIES TIMEOUT 200 LABELS "gui;wall")
add_test(NAME gui.hold_budget COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/hold_budget_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.hold_budget PROPERTIES TIMEOUT 280 LABELS "gui;wall")
add_test(NAME gui.tune_budget COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/tune_budget_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.tune_budget PROPERTIES TIMEOUT 280 LABELS "gui;wall")
add_test(NAME gui.synthetic COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/gui/synthetic_wall_test.sh"
         $<TARGET_FILE:voltune-head> "${PROJECT_SOURCE_DIR}")
set_tests_properties(gui.synthetic PROPERTIES TIMEOUT 180 LABELS "gui")
add_test(NAME wall.windowed COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/wall/windowed_wall_test.sh"
         "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}")
set_tests_properties(wall.windowed PROPERTIES TIMEOUT 300 LABELS "wall;gui")

# Multi-host (issue 12): head and daemons in network namespaces of their own,
# joined by veth pairs, with CURVE keys; the wall image must equal a loopback
# run's. Needs root and `ip netns`/veth, otherwise skipped (exit 77).
add_test(NAME wall.netns COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/wall/netns_wall_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display>)
set_tests_properties(wall.netns PROPERTIES TIMEOUT 240 LABELS "wall" SKIP_RETURN_CODE 77)

# scripts/launch-wall.sh as operators use it: daemons it starts kept across
# several head sessions (each renders its own scene), a killed head, stop,
# stale pid files, a daemon failing at start, hostile node ids, the ssh path,
# two network namespaces with one wall file (needs root; else that case skips).
add_test(NAME wall.launch COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/wall/launch_wall_test.sh"
         "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}")
set_tests_properties(wall.launch PROPERTIES TIMEOUT 300 LABELS wall)

# Issue 22: a record port inside the kernel's local port range (namespaces of
# the test's own): daemons kept across sessions join every one of 20 within
# 5 s, though their records sockets connect to themselves. Needs root.
add_test(NAME wall.port-range COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/wall/port_range_join_test.sh"
         $<TARGET_FILE:voltune-head> "${PROJECT_BINARY_DIR}" "${PROJECT_SOURCE_DIR}")
set_tests_properties(wall.port-range PROPERTIES TIMEOUT 240 LABELS wall SKIP_RETURN_CODE 77)

# The loaders and JSON-file readers built again with ASan + UBSan, whatever
# the build type, and run on every bad file of issue 12 and on good files of
# every format (tests/probe/, docs/robustness.md "Bad files"). A separate
# target, so the normal build stays as it is; about a minute to compile.
set(voltune_probe_sources
  common/base64.cpp common/camera.cpp common/jet_volume.cpp common/metaimage_loader.cpp common/nrrd_loader.cpp
  common/procedural_volumes.cpp common/raw_loader.cpp common/render_params.cpp common/strict_json.cpp common/nearest_name.cpp
  common/text_values.cpp common/transfer_function.cpp common/paraview_tf.cpp common/volume.cpp common/volume_detail.cpp common/regular_file.cpp common/volume_access.cpp
  common/volume_io.cpp common/vti_loader.cpp common/wall_config.cpp head/wall/session_script.cpp
  head/study/sweep_views.cpp)
list(TRANSFORM voltune_probe_sources PREPEND "${PROJECT_SOURCE_DIR}/")
add_executable(probe_loaders probe/probe_loaders.cpp ${voltune_probe_sources})
target_include_directories(probe_loaders PRIVATE "${PROJECT_SOURCE_DIR}")
target_include_directories(probe_loaders SYSTEM PRIVATE "${TEEM_INCLUDE_DIR}")
target_compile_definitions(probe_loaders PRIVATE GLM_ENABLE_EXPERIMENTAL VOLTUNE_PROBE_HEAD
  VOLTUNE_SHARED_DATA="${VOLTUNE_SHARED_DATA}" VOLTUNE_SOURCE_DIR="${PROJECT_SOURCE_DIR}")
# -O1 -g1: quick to compile, readable reports; -UNDEBUG: asserts on as well.
target_compile_options(probe_loaders PRIVATE -O1 -g1 -UNDEBUG -fno-omit-frame-pointer
  -fsanitize=address,undefined -fno-sanitize-recover=all)
target_link_options(probe_loaders PRIVATE -fsanitize=address,undefined)
find_package(pugixml 1.11 REQUIRED CONFIG)  # vti_loader.cpp (common/CMakeLists.txt finds it for voltune_common)
target_link_libraries(probe_loaders PRIVATE voltune_catch_main voltune_warnings glm::glm
  nlohmann_json::nlohmann_json ZLIB::ZLIB Threads::Threads ${TEEM_LIBRARY} pugixml::pugixml)
add_test(NAME probe.loaders COMMAND probe_loaders)
set_tests_properties(probe.loaders PROPERTIES TIMEOUT 120 LABELS probe ENVIRONMENT
  "ASAN_OPTIONS=halt_on_error=1:abort_on_error=1:detect_leaks=1:max_allocation_size_mb=256:quarantine_size_mb=16;UBSAN_OPTIONS=halt_on_error=1:print_stacktrace=1")

# `voltune-head run` and `voltune-display serve` as a user runs them: no
# daemons up, --local, an --out of an earlier run, SIGTERM, volume paths and
# data_dirs, walls beyond loopback without keys, a bind address the host lacks.
add_test(NAME wall.run-cli COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/wall/run_cli_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display>)
set_tests_properties(wall.run-cli PROPERTIES TIMEOUT 300 LABELS wall)

# Flying compiles nothing on lavapipe: a session of new cameras adds no entry
# to the shader cache a fixed-view session filled (the camera is read from a
# storage buffer, whose values lavapipe never inlines).
add_test(NAME wall.camera-no-recompile COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/wall/camera_no_recompile_test.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune-display> "${PROJECT_SOURCE_DIR}")
set_tests_properties(wall.camera-no-recompile PROPERTIES TIMEOUT 300 LABELS wall)

# The parts' include rules (docs/architecture.md, "The shared GPU core"):
# head/ and display/ never include each other, the pure common part includes
# no Vulkan, GLFW or ZeroMQ header, common/gpu and common/net stay apart; and
# head/ calls no raw vkDestroy* (the owners of common/gpu do). A second run plants one bad include per rule in a temporary tree and
# expects each reported; a third checks the head's link closure and the
# built head's symbols: no ray caster.
add_test(NAME arch.includes COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/arch/check_includes.py"
         "${PROJECT_SOURCE_DIR}")
add_test(NAME arch.includes-self-test COMMAND /usr/bin/python3 "${CMAKE_CURRENT_SOURCE_DIR}/arch/check_includes.py"
         --self-test)
# voltune-head's link closure (every target it links, all the way down), for
# arch.head-binary to check that no library of display/ is among them.
function(voltune_link_closure target out)
  set(seen "")
  set(todo ${target})
  while(todo)
    list(POP_FRONT todo t)
    string(REGEX REPLACE "^\\$<LINK_ONLY:(.*)>$" "\\1" t "${t}")
    if(NOT TARGET "${t}" OR t IN_LIST seen)
      continue()
    endif()
    list(APPEND seen "${t}")
    foreach(property LINK_LIBRARIES INTERFACE_LINK_LIBRARIES)
      get_target_property(libs "${t}" ${property})
      if(libs)
        list(APPEND todo ${libs})
      endif()
    endforeach()
  endwhile()
  list(REMOVE_ITEM seen ${target})
  set(${out} "${seen}" PARENT_SCOPE)
endfunction()
voltune_link_closure(voltune-head voltune_head_links)
list(JOIN voltune_head_links "," voltune_head_links)
add_test(NAME arch.head-binary COMMAND "${CMAKE_CURRENT_SOURCE_DIR}/arch/check_head_binary.sh"
         $<TARGET_FILE:voltune-head> $<TARGET_FILE:voltune_display> "${voltune_head_links}")
set_tests_properties(arch.includes arch.includes-self-test arch.head-binary PROPERTIES TIMEOUT 30 LABELS arch)

# catch_discover_tests splits a test name at ';' into two tests that match
# nothing: the name must say it another way.
add_test(NAME arch.test-names COMMAND bash -c
         "! grep -rnE 'TEST_CASE\\(\"[^\"]*;' '${CMAKE_CURRENT_SOURCE_DIR}' --include=*.cpp")
set_tests_properties(arch.test-names PROPERTIES LABELS arch)

# Docs that run (docs/developing.md): every command block of README.md and
# docs/*.md is run the way the doc says, in a copy of configs/, scripts/ and
# docs/ with this build linked in, and must exit as the doc says; a block
# without a language fails (no command hides). A [ci: runs ...] directive
# beside a long command names the small-scale variant run here.
file(GLOB voltune_docs RELATIVE "${PROJECT_SOURCE_DIR}" CONFIGURE_DEPENDS
     "${PROJECT_SOURCE_DIR}/README.md" "${PROJECT_SOURCE_DIR}/docs/*.md")
foreach(doc IN LISTS voltune_docs)
  get_filename_component(doc_name "${doc}" NAME_WE)
  add_test(NAME docs.${doc_name} COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/docs/run_doc_commands.py"
           --doc "${doc}" --source "${PROJECT_SOURCE_DIR}" --build "${PROJECT_BINARY_DIR}")
  set_tests_properties(docs.${doc_name} PROPERTIES TIMEOUT 900 LABELS docs)
endforeach()
# The long ones first in a fresh build dir (ctest has no timings yet): a
# five-minute test started last would be a five-minute tail.
set_tests_properties(docs.README PROPERTIES COST 400)
set_tests_properties(docs.study docs.gui docs.vtk-comparison PROPERTIES COST 150)
add_test(NAME docs.runner-self-test COMMAND python3 "${CMAKE_CURRENT_SOURCE_DIR}/docs/run_doc_commands.py" --self-test)
set_tests_properties(docs.runner-self-test PROPERTIES TIMEOUT 60 LABELS "docs;arch")
