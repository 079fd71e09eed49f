// mimi sessions: a data folder's recordings at a glance, as a lab checks a study's progress: who
// has been run on which task, what is unfinished, how the finished sessions balance the A/B
// orders, which participant IDs were used twice, which files are not readable recordings, and
// each session's results so far (its phases' true rewards, and how its MI ranked them).
#include <spdlog/fmt/fmt.h>

#include <filesystem>
#include <iostream>
#include <memory>
#include <set>

#include "app/cli_util.h"
#include "app/commands.h"
#include "engine/study_folder.h"
#include "engine/utf8.h"

namespace mimi {

namespace {
struct SessionsOptions {
  std::string folder;
  bool json = false;
};

std::string file_name(const std::string& path) {
  return printable_line(std::filesystem::path(path).filename().string());
}

nlohmann::json session_json(const FolderSession& s) {
  return {{"file", s.path},
          {"participant", s.participant},
          {"task", s.task},
          {"order", s.order},
          {"state", s.state},
          {"device", s.device},
          {"episodes", s.summary.episodes},
          {"episodes_planned",
           s.episodes_planned > 0 ? nlohmann::json(s.episodes_planned) : nlohmann::json()},
          {"notes", s.notes},
          {"summary", to_json(s.summary)},
          {"started_at", s.started_at},
          {"ended_at", s.ended_at.empty() ? nlohmann::json() : nlohmann::json(s.ended_at)}};
}

nlohmann::json task_json(const StudyFolder& folder, const std::string& task) {
  int sessions = 0, finished = 0;
  for (const FolderSession& s : folder.sessions) {
    sessions += s.task == task;
    finished += s.task == task && !s.unfinished();
  }
  const TaskResults results = finished_results(folder, task);
  return {{"sessions", sessions},
          {"finished", finished},
          {"finished_results",
           {{"a_true_reward", number(results.a_true_reward)},
            {"b_last50_true_reward", number(results.b_last50_true_reward)},
            {"spearman_mi_true", number(results.spearman_mi_true)}}},
          {"unfinished", sessions - finished},
          {"finished_orders", finished_orders(folder, task)},
          {"repeated_participants", repeated_participants(folder, task)},
          {"next_participant", next_free_participant(folder, task)}};
}

void print_plain(const StudyFolder& folder, const std::set<std::string>& tasks) {
  constexpr const char* kRow =
      "{:>11}  {:6}  {:5}  {:11}  {:>9}  {:>8}  {:>8}  {:>5}  {:>5}  {:12}  {:24}  {}\n";
  if (folder.sessions.empty()) std::cout << printable_line(folder.dir) << ": no recordings\n";
  if (!folder.sessions.empty())
    std::cout << fmt::format(kRow, "participant", "task", "order", "state", "episodes", "A reward",
                             "B last50", "rho", "notes", "device", "started", "file");
  for (const FolderSession& s : folder.sessions) {
    const std::string episodes =
        std::to_string(s.summary.episodes) +
        (s.episodes_planned > 0 ? "/" + std::to_string(s.episodes_planned) : "");
    const SessionSummary& r = s.summary;
    std::cout << fmt::format(kRow, s.participant, s.task, s.order, s.state, episodes,
                             fixed(r.a_true_reward, 4), fixed(r.b_last50_true_reward, 4),
                             fixed(r.spearman_mi_true, 2), s.notes, printable_line(s.device),
                             printable_line(s.started_at), file_name(s.path));
  }
  for (const std::string& task : tasks) {
    const nlohmann::json t = task_json(folder, task);
    std::string line =
        fmt::format("{}: {} finished (AB {}, BA {}), {} unfinished; next unused participant ID {}",
                    task, t["finished"].get<int>(), t["finished_orders"]["AB"].get<int>(),
                    t["finished_orders"]["BA"].get<int>(), t["unfinished"].get<int>(),
                    t["next_participant"].get<int>());
    for (const int p : t["repeated_participants"])
      line +=
          fmt::format("; participant {} has {} sessions", p, sessions_of(folder, task, p).size());
    const nlohmann::json& results = t["finished_results"];
    const auto result = [&](const char* key, int digits) {
      return results[key].is_null() ? "-" : fixed(results[key].get<double>(), digits);
    };
    if (t["finished"].get<int>() > 0)
      line += fmt::format(
          "\n  over the {} finished: phase A reward {}, phase B last 50 episodes {}, rho(MI, "
          "reward) {}",
          t["finished"].get<int>(), result("a_true_reward", 4), result("b_last50_true_reward", 4),
          result("spearman_mi_true", 2));
    std::cout << line << "\n";
  }
  for (const UnreadableRecording& u : folder.unreadable)
    std::cout << "not a readable recording: " << file_name(u.path) << ": "
              << printable_line(u.error) << "\n";
}

int run_sessions(const SessionsOptions& o) {
  std::error_code ec;
  if (o.folder.empty()) throw UsageError("the data folder: an empty path");
  if (!std::filesystem::exists(o.folder, ec))
    throw UsageError("folder " + o.folder + " does not exist");
  if (!std::filesystem::is_directory(o.folder, ec))
    throw UsageError(o.folder + " is not a folder (give the data folder the recordings are in)");
  const StudyFolder folder = scan_study_folder(o.folder);
  std::set<std::string> tasks;
  for (const FolderSession& s : folder.sessions) tasks.insert(s.task);
  if (!o.json) {
    print_plain(folder, tasks);
    return 0;
  }
  nlohmann::json sessions = nlohmann::json::array(), unreadable = nlohmann::json::array(),
                 per_task = nlohmann::json::object();
  for (const FolderSession& s : folder.sessions) sessions.push_back(session_json(s));
  for (const UnreadableRecording& u : folder.unreadable)
    unreadable.push_back({{"file", u.path}, {"error", u.error}});
  for (const std::string& task : tasks) per_task[task] = task_json(folder, task);
  print_report({{"folder", o.folder},
                {"sessions", sessions},
                {"unreadable", unreadable},
                {"tasks", per_task}},
               true);
  return 0;
}
}  // namespace

Subcommand add_sessions_command(CLI::App& app) {
  auto o = std::make_shared<SessionsOptions>();
  CLI::App* sub = app.add_subcommand(
      "sessions",
      "A data folder's recordings: participant, task, order, state (finished, aborted, running, "
      "interrupted), episodes and notes of each, then per task the finished sessions by A/B "
      "order, the participant IDs used twice and the next unused one");
  sub->add_option("folder", o->folder, "The data folder (where the recordings are)")->required();
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {sub, [o] { return run_sessions(*o); }};
}

}  // namespace mimi
