# mimi_cli: the subcommands (one cmd_*.cpp each), the headless scene rasteriser and the GUI.
find_package(SDL2 REQUIRED)
find_package(OpenGL REQUIRED)

# Dear ImGui 1.86 comes from Debian as a static library; its SDL2 and OpenGL 3 backends come as
# sources. They are compiled here without our warnings: they are not our code.
set(IMGUI_BACKENDS_DIR /usr/share/doc/libimgui-dev/examples/backends)
add_library(imgui_backends STATIC ${IMGUI_BACKENDS_DIR}/imgui_impl_sdl.cpp ${IMGUI_BACKENDS_DIR}/imgui_impl_opengl3.cpp)
target_include_directories(imgui_backends SYSTEM PUBLIC /usr/include/imgui /usr/include/imgui/backends)
# UBSan stays off there too: the GL loader's table lookup indexes one past its declared array.
target_compile_options(imgui_backends PRIVATE -w $<$<STREQUAL:${MIMI_SANITIZE},address>:-fno-sanitize=undefined>)
target_link_libraries(imgui_backends PUBLIC imgui stb SDL2::SDL2 OpenGL::GL ${CMAKE_DL_LIBS})

# What the subcommands and the GUI share, headless: CLI helpers, session files, the OpenCV scene
# rasteriser, replayed episodes (their kept camera frames too) and their video export.
add_library(mimi_app_core STATIC cli_util.cpp removed_on_signal.cpp partial_file.cpp session_files.cpp scene_raster.cpp episode_replay.cpp video_export.cpp
  camera_frames.cpp)
target_include_directories(mimi_app_core PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(mimi_app_core PUBLIC engine vision ${OpenCV_LIBS} CLI11::CLI11 nlohmann_json::nlohmann_json
  spdlog::spdlog)

# What the GUI's render loop and its study runner thread share; headless, so that TSan tests it.
add_library(session_link STATIC gui/session_link.cpp)
target_include_directories(session_link PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(session_link PUBLIC engine Threads::Threads)

# Right-to-left participant texts: the Unicode bidirectional algorithm and Arabic joining.
find_package(PkgConfig REQUIRED)
pkg_check_modules(FRIBIDI REQUIRED IMPORTED_TARGET fribidi)

file(GLOB gui_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/gui/*.cpp)
list(REMOVE_ITEM gui_sources ${CMAKE_CURRENT_SOURCE_DIR}/gui/session_link.cpp)
add_library(mimi_gui STATIC ${gui_sources})
target_link_libraries(mimi_gui PUBLIC mimi_app_core session_link vision imgui_backends Threads::Threads)
target_link_libraries(mimi_gui PRIVATE PkgConfig::FRIBIDI)
# Which monitors are lit now (SDL 2.26 does not hear of one unplugged under X11).
find_package(X11 REQUIRED)
if(NOT X11_Xrandr_FOUND)
  message(FATAL_ERROR "libXrandr is needed (Debian package libxrandr-dev)")
endif()
target_link_libraries(mimi_gui PRIVATE X11::X11 X11::Xrandr)
# Xlib's macros (None, Status, Bool) must not reach the files batched with it.
set_source_files_properties(gui/display_watch.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_compile_definitions(mimi_gui PRIVATE MIMI_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")

file(GLOB command_sources CONFIGURE_DEPENDS ${CMAKE_CURRENT_SOURCE_DIR}/cmd_*.cpp
     ${CMAKE_CURRENT_SOURCE_DIR}/bench_*.cpp)
add_library(mimi_cli STATIC ${command_sources})
target_link_libraries(mimi_cli PUBLIC envs estimator optimizer engine vision mimi_app_core mimi_gui Threads::Threads)
target_compile_definitions(mimi_cli PUBLIC MIMI_VERSION="${PROJECT_VERSION}"
  MIMI_ASSETS_DIR="${PROJECT_SOURCE_DIR}/assets")
# mimi bench hands makes its moving-hand video from the test photo beside the project.
target_compile_definitions(mimi_cli PRIVATE
  MIMI_HAND_PHOTO="${PROJECT_SOURCE_DIR}/../shared/testdata/hands/palm_open.jpg")

add_executable(mimi main.cpp)
target_link_libraries(mimi PRIVATE mimi_cli)
