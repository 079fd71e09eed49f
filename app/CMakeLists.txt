# mimi_cli: the subcommands (one cmd_*.cpp each) and the headless scene rasteriser.
# The GUI joins this folder with the desktop-app issue.
file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_library(mimi_cli STATIC ${command_sources} scene_raster.cpp cli_util.cpp)
target_include_directories(mimi_cli PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mimi_cli PUBLIC envs estimator optimizer engine
  ${OpenCV_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
target_compile_definitions(mimi_cli PUBLIC MIMI_VERSION="${PROJECT_VERSION}")

add_executable(mimi main.cpp)
target_link_libraries(mimi PRIVATE mimi_cli)
