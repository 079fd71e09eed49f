#include "engine/study_folder.h"

#include <algorithm>
#include <cmath>
#include <filesystem>

#include "engine/path_kind.h"
#include "engine/recorder.h"
#include "engine/recording_lock.h"
#include "engine/session_notes.h"
#include "engine/stats.h"
#include "engine/study_config.h"

namespace mimi {

namespace {
namespace fs = std::filesystem;

// Changes whenever the recording does: SQLite writes into the WAL and checkpoints into the file.
std::string stamp_of(const fs::path& file) {
  std::string out;
  for (const fs::path& p : {file, fs::path(file.string() + "-wal")}) {
    std::error_code ec;
    const auto size = fs::file_size(p, ec);
    const auto time = fs::last_write_time(p, ec);
    out += ec ? "-;"
              : std::to_string(size) + ":" + std::to_string(time.time_since_epoch().count()) + ";";
  }
  return out;
}

int planned_episodes(const SessionRecord& s) {
  try {
    const StudyConfig c = parse_study_config(s.config, "the recorded config");
    return c.practice_episodes +
           c.episodes_per_block * (c.phase_a_interfaces + c.phase_b_interfaces);
  } catch (const std::exception&) {
    return 0;  // a config this version no longer reads: the count alone is still worth showing
  }
}

FolderSession read_session(const std::string& path) {
  const Recorder r = Recorder::open_to_read(path);
  const SessionRecord s = r.session();
  FolderSession out;
  out.path = path;
  out.task = s.task;
  out.order = s.phase_order;
  // A simulated user is named as the log names it: sim:adaptive (the profile alone read as a
  // device).
  out.device = s.source.contains("device")    ? s.source.value("device", std::string("?"))
               : s.source.contains("profile") ? "sim:" + s.source.value("profile", std::string("?"))
                                              : "?";
  out.started_at = s.started_at;
  out.ended_at = s.ended_at;
  out.state = s.status;
  out.participant = s.participant;
  out.episodes_planned = planned_episodes(s);
  out.notes = static_cast<int>(notes_of(r).size());
  out.summary = summarize(r);
  return out;
}
}  // namespace

std::string data_folder_problem(const std::string& dir) {
  const PathKind kind = path_kind(dir);
  if (kind == PathKind::folder) return "";
  if (kind != PathKind::nothing) return "not a folder (a file has that name)";
  const fs::path parent = fs::path(dir).parent_path();
  const PathKind parent_kind = parent.empty() ? PathKind::folder : path_kind(parent);
  if (parent_kind == PathKind::nothing) return "no folder " + parent.string() + " to make it in";
  if (parent_kind != PathKind::folder) return parent.string() + " is a file, not a folder";
  return "";
}

StudyFolder scan_study_folder(const std::string& dir, const StudyFolder* previous) {
  StudyFolder folder;
  folder.dir = dir;
  folder.unusable = data_folder_problem(dir);
  if (dir.empty() || path_kind(dir) != PathKind::folder) return folder;
  std::error_code ec;
  std::vector<fs::path> files;
  for (const auto& entry : fs::directory_iterator(dir, ec))
    if (entry.path().extension() == ".sqlite") files.push_back(entry.path());
  std::sort(files.begin(), files.end());
  for (const fs::path& file : files) {
    const std::string path = file.string(), stamp = stamp_of(file);
    folder.stamps[path] = stamp;
    const bool unchanged = previous && previous->dir == dir && previous->stamps.count(path) &&
                           previous->stamps.at(path) == stamp;
    if (unchanged) {
      const auto same = [&](const auto& x) { return x.path == path; };
      const auto s = std::find_if(previous->sessions.begin(), previous->sessions.end(), same);
      if (s != previous->sessions.end()) folder.sessions.push_back(*s);
      const auto u = std::find_if(previous->unreadable.begin(), previous->unreadable.end(), same);
      if (u != previous->unreadable.end()) folder.unreadable.push_back(*u);
      if (s != previous->sessions.end() || u != previous->unreadable.end()) continue;
    }
    try {
      folder.sessions.push_back(read_session(path));
    } catch (const std::exception& e) {
      folder.unreadable.push_back({path, e.what()});
    }
  }
  // Whether a session holds the file can change without the file changing: asked every time.
  for (FolderSession& s : folder.sessions) s.state = session_state(s.state, s.path);
  std::stable_sort(
      folder.sessions.begin(), folder.sessions.end(),
      [](const FolderSession& a, const FolderSession& b) { return a.started_at > b.started_at; });
  return folder;
}

std::vector<FolderSession> sessions_of(const StudyFolder& folder, const std::string& task,
                                       int participant) {
  std::vector<FolderSession> out;
  for (const FolderSession& s : folder.sessions)
    if (s.task == task && s.participant == participant) out.push_back(s);
  return out;
}

int next_free_participant(const StudyFolder& folder, const std::string& task) {
  int next = 0;
  for (const FolderSession& s : folder.sessions)
    if (s.task == task) next = std::max(next, s.participant + 1);
  return next;
}

std::map<std::string, int> finished_orders(const StudyFolder& folder, const std::string& task) {
  std::map<std::string, int> out{{"AB", 0}, {"BA", 0}};
  for (const FolderSession& s : folder.sessions)
    if (s.task == task && s.state == "finished") ++out[s.order];
  return out;
}

std::vector<int> repeated_participants(const StudyFolder& folder, const std::string& task) {
  std::map<int, int> count;
  for (const FolderSession& s : folder.sessions)
    if (s.task == task) ++count[s.participant];
  std::vector<int> out;
  for (const auto& [participant, n] : count)
    if (n > 1) out.push_back(participant);
  return out;
}

TaskResults finished_results(const StudyFolder& folder, const std::string& task) {
  TaskResults out;
  std::vector<double> a, b, rho;
  const auto add = [](std::vector<double>& to, double v) {
    if (std::isfinite(v)) to.push_back(v);  // a config without that phase, or too few blocks
  };
  for (const FolderSession& s : folder.sessions)
    if (s.task == task && s.state == "finished") {
      ++out.sessions;
      add(a, s.summary.a_true_reward);
      add(b, s.summary.b_last50_true_reward);
      add(rho, s.summary.spearman_mi_true);
    }
  out.a_true_reward = mean(a);
  out.b_last50_true_reward = mean(b);
  out.spearman_mi_true = mean(rho);
  return out;
}

}  // namespace mimi
