# voltune_common: value types and pure logic (no Vulkan, no GLFW, no ZeroMQ).
file(GLOB common_sources CONFIGURE_DEPENDS "${CMAKE_CURRENT_SOURCE_DIR}/*.cpp")
add_library(voltune_common STATIC ${common_sources})
find_package(pugixml 1.11 REQUIRED CONFIG)  # .vti headers (vti_loader.cpp); Debian's libpugixml-dev ships the config
target_include_directories(voltune_common PUBLIC "${PROJECT_SOURCE_DIR}")
target_include_directories(voltune_common SYSTEM PRIVATE "${TEEM_INCLUDE_DIR}")
target_compile_definitions(voltune_common PUBLIC GLM_ENABLE_EXPERIMENTAL)
target_link_libraries(voltune_common
  PUBLIC glm::glm nlohmann_json::nlohmann_json CLI11::CLI11 Threads::Threads
  PRIVATE voltune_warnings PkgConfig::STB ZLIB::ZLIB ${TEEM_LIBRARY} pugixml::pugixml)
add_subdirectory(net)
add_subdirectory(gpu)
