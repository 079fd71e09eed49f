add_library(engine STATIC
  command_source.cpp
  cursor_user.cpp
  episode_data.cpp
  interface.cpp
  json_file.cpp
  lander_user.cpp
  offline_eval.cpp
  participant_texts.cpp
  path_kind.cpp
  recorder.cpp
  recording_export.cpp
  recording_lock.cpp
  session_notes.cpp
  session_summary.cpp
  stats.cpp
  study_config.cpp
  study_folder.cpp
  study_session.cpp
  task.cpp
  udp_address.cpp
  udp_command_stream.cpp
  udp_sender.cpp
  udp_state_stream.cpp
  utf8.cpp)
target_include_directories(engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine PUBLIC envs estimator optimizer Eigen3::Eigen SQLite::SQLite3
  nlohmann_json::nlohmann_json spdlog::spdlog Threads::Threads)
target_compile_definitions(engine PRIVATE MIMI_ENGINE_VERSION="${PROJECT_VERSION}")
