#include "app/session_files.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <filesystem>

#include "app/cli_util.h"

namespace mimi {

std::string log_path_for(const std::string& recording) {
  return std::filesystem::path(recording).replace_extension(".log").string();
}

SessionLog::SessionLog(const std::string& recording) : previous_(spdlog::default_logger()) {
  auto file = std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_path_for(recording));
  auto console = std::make_shared<spdlog::sinks::stderr_color_sink_mt>();
  auto logger = std::make_shared<spdlog::logger>("session", spdlog::sinks_init_list{console, file});
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

SessionLog::~SessionLog() {
  spdlog::set_default_logger(previous_);
}

std::string low_space_warning(const std::string& dir, const std::string& task, bool camera_video) {
  const double session_mb = task == "lander" ? 20.0 : 7.0;  // measured on the paper's studies
  const double needed_mb = camera_video ? 4000.0 : 3 * session_mb;
  std::error_code ec;
  std::filesystem::path at = std::filesystem::absolute(dir, ec);
  while (!ec && !std::filesystem::exists(at, ec) && at.has_relative_path())
    at = at.parent_path();  // the folder is made when the session starts
  const std::filesystem::space_info space = std::filesystem::space(at, ec);
  if (ec) return "";
  const double free_mb = static_cast<double>(space.available) / 1e6;
  if (free_mb >= needed_mb) return "";
  return fmt::format("only {:.1f} MB free for {}: a {} session records about {:.0f} MB{}", free_mb,
                     dir, task, session_mb,
                     camera_video ? ", and kept camera video about 1 MB a second" : "");
}

void warn_if_disk_is_nearly_full(const std::string& recording, const std::string& task,
                                 bool camera_video) {
  const std::string folder = std::filesystem::absolute(recording).parent_path().string();
  if (const std::string w = low_space_warning(folder, task, camera_video); !w.empty())
    spdlog::warn("{}", w);
}

void remove_recording(const std::string& recording) {
  for (const std::string& p :
       {recording, recording + "-wal", recording + "-shm", log_path_for(recording)})
    std::filesystem::remove(p);
}

nlohmann::json sim_source_description(const std::string& task, const std::string& profile,
                                      double intuitive_angle, std::uint64_t seed) {
  return {{"kind", "sim"},
          {"task", task},
          {"profile", profile},
          {"intuitive_angle", intuitive_angle},
          {"seed", seed}};
}

nlohmann::json device_source_description(const std::string& device, int dim) {
  return {{"kind", "device"}, {"device", device}, {"dim", dim}};
}

std::unique_ptr<CommandSource> source_from(const nlohmann::json& d) {
  try {
    const std::string kind = d.value("kind", "sim");
    if (kind == "device")
      return std::make_unique<LatestCommandSource>(d.at("device").get<std::string>(),
                                                   d.at("dim").get<int>());
    return make_sim_source(d.at("task").get<std::string>(), d.at("profile").get<std::string>(),
                           d.at("intuitive_angle").get<double>(),
                           d.at("seed").get<std::uint64_t>());
  } catch (const nlohmann::json::exception&) {
    throw UsageError("the recording's command source cannot be recreated: " + d.dump());
  }
}

}  // namespace mimi
