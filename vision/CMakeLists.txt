# vision: webcam hand tracking (MediaPipe's palm detector and hand landmark models run as ONNX
# by OpenCV dnn), the finger-distance command and the capture/tracking threads. No GUI code.
add_library(vision STATIC
  camera_capture.cpp
  camera_video_writer.cpp
  command_features.cpp
  hand_models.cpp
  hand_roi.cpp
  hand_skeleton.cpp
  hand_tracker.cpp
  hand_tracking_thread.cpp
  palm_anchors.cpp
  palm_decoder.cpp
  synthetic_video.cpp)
target_include_directories(vision PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(vision PUBLIC ${OpenCV_LIBS}
  Eigen3::Eigen nlohmann_json::nlohmann_json Threads::Threads)
# Where the converted models live unless MIMI_MODELS_DIR or an explicit folder says otherwise.
target_compile_definitions(vision PRIVATE MIMI_DEFAULT_MODELS_DIR="${PROJECT_SOURCE_DIR}/models/hands")
