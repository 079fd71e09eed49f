#include "app/session_files.h"

#include <spdlog/sinks/basic_file_sink.h>
#include <spdlog/sinks/stdout_color_sinks.h>

#include <algorithm>
#include <filesystem>
#include <optional>

#include "app/cli_util.h"
#include "app/printable_sink.h"
#include "engine/recorder.h"

namespace mimi {

std::string log_path_for(const std::string& recording) {
  return std::filesystem::path(recording).replace_extension(".log").string();
}

std::string new_recording_path(const std::string& dir, int participant, const std::string& task,
                               const std::string& stamp) {
  const std::string stem = "p" + std::to_string(participant) + "_" + task + "_" + stamp;
  for (int n = 1;; ++n) {
    std::string name = stem;
    if (n > 1) name.append("-").append(std::to_string(n));
    const std::string path = (std::filesystem::path(dir) / name.append(".sqlite")).string();
    if (!recording_path_in_use(path)) return path;
  }
}

SessionLog::SessionLog(const std::string& recording) : previous_(spdlog::default_logger()) {
  auto file =
      printable(std::make_shared<spdlog::sinks::basic_file_sink_mt>(log_path_for(recording)));
  auto console = printable(std::make_shared<spdlog::sinks::stderr_color_sink_mt>());
  auto logger = std::make_shared<spdlog::logger>("session", spdlog::sinks_init_list{console, file});
  logger->set_pattern("[%Y-%m-%d %H:%M:%S.%e] [%l] %v");
  logger->flush_on(spdlog::level::info);
  spdlog::set_default_logger(logger);
}

SessionLog::~SessionLog() {
  spdlog::set_default_logger(previous_);
}

namespace {
// Measured on recordings of the paper's protocols: a cursor session (360 episodes) takes about
// 7 MB, a lander session (235 episodes) about 20 MB.
double session_mb(const std::string& task) {
  return task == "lander" ? 20.0 : 7.0;
}
double episode_mb(const std::string& task) {
  return session_mb(task) / (task == "lander" ? 235 : 360);
}
// The space a program may still write at path, in MB; nullopt when it cannot be read.
std::optional<double> free_mb_at(const std::filesystem::path& path) {
  std::error_code ec;
  const std::filesystem::space_info space = std::filesystem::space(path, ec);
  if (ec) return std::nullopt;
  return static_cast<double>(space.available) / 1e6;
}
}  // namespace

std::string low_space_warning(const std::string& dir, const std::string& task, bool camera_video) {
  const double needed_mb = camera_video ? 4000.0 : 3 * session_mb(task);
  std::error_code ec;
  std::filesystem::path at = std::filesystem::absolute(dir, ec);
  while (!ec && !std::filesystem::exists(at, ec) && at.has_relative_path())
    at = at.parent_path();  // the folder is made when the session starts
  const std::optional<double> free_mb = ec ? std::nullopt : free_mb_at(at);
  if (!free_mb || *free_mb >= needed_mb) return "";
  return fmt::format("only {:.1f} MB free for {}: a {} session records about {:.0f} MB{}", *free_mb,
                     dir, task, session_mb(task),
                     camera_video ? ", and kept camera video about 1 MB a second" : "");
}

void warn_if_disk_is_nearly_full(const std::string& recording, const std::string& task,
                                 bool camera_video) {
  const std::string folder = std::filesystem::absolute(recording).parent_path().string();
  if (const std::string w = low_space_warning(folder, task, camera_video); !w.empty())
    spdlog::warn("{}", w);
}

SessionDiskUse session_disk_use(const std::string& recording, const std::string& task,
                                int episodes_done, int episodes_total) {
  SessionDiskUse use;
  namespace fs = std::filesystem;
  std::error_code ec;
  const fs::path path = fs::absolute(recording, ec);
  if (ec) return use;
  const std::string name = path.filename().string();  // FILE.sqlite, -wal, -shm, .camera-N.avi
  double video_mb = 0;
  for (fs::directory_iterator it(path.parent_path(), ec), end; !ec && it != end; it.increment(ec)) {
    std::error_code file_ec;  // a file may go between listing and reading (SQLite's -shm)
    const double mb = static_cast<double>(it->file_size(file_ec)) / 1e6;
    const std::string file = it->path().filename().string();
    if (file_ec || file.rfind(name, 0) != 0) continue;
    use.written_mb += mb;
    if (file.find(".camera-") != std::string::npos) video_mb += mb;
  }
  // The recording's own files grow unevenly (the WAL fills to its limit early, then is reused),
  // so their share comes from measured sessions; camera video grows steadily.
  const int left = std::max(0, episodes_total - episodes_done);
  use.remaining_mb = episode_mb(task) * left;
  if (episodes_done > 0) use.remaining_mb += video_mb / episodes_done * left;
  use.free_mb = free_mb_at(path.parent_path()).value_or(-1);
  return use;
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
