// mimi sim: a whole study session headless, with a simulated user, recorded to SQLite.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <utility>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/session_files.h"
#include "engine/recording_lock.h"
#include "engine/session_summary.h"
#include "engine/study_session.h"
#include "estimator/dense.h"

namespace mimi {

namespace {
struct SimOptions {
  std::string task;  // empty: the config's, else cursor
  std::string user;
  double intuitive_angle = 0.0;
  int participant = 0;
  std::string order;
  std::string config;
  std::uint64_t seed = 0;
  int threads = -1;  // -1: the config's
  std::string out;
  bool resume = false;
  bool force = false;
  bool pauses = false;
  bool json = false;
  const CLI::App* cli = nullptr;  // to ask which flags were given
};

// A one-line progress bar on a terminal; a line per block otherwise.
void print_progress(const SessionProgress& p) {
  static int last_block = -1;
  if (isatty(STDERR_FILENO)) {
    const int width = 30,
              filled = p.episodes_total ? width * p.episodes_done / p.episodes_total : width;
    std::fprintf(stderr, "\r[%s%s] %d/%d episodes, block %d/%d (%s)  ",
                 std::string(filled, '#').c_str(), std::string(width - filled, ' ').c_str(),
                 p.episodes_done, p.episodes_total, p.block + 1, p.blocks_total, p.phase.c_str());
    if (p.episodes_done == p.episodes_total) std::fprintf(stderr, "\n");
  } else if (p.block != last_block) {
    std::fprintf(stderr, "progress: block %d/%d (%s), %d/%d episodes\n", p.block + 1,
                 p.blocks_total, p.phase.c_str(), p.episodes_done, p.episodes_total);
  }
  last_block = p.block;
}

// Runs the session to its end and prints the report.
int finish_sim(const SimOptions& o, StudySession& session,
               std::chrono::steady_clock::time_point start) {
  session.on_progress = print_progress;
  session.run();
  nlohmann::json report = to_json(summarize(session.recorder()));
  report["seconds"] =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  report["recording"] = o.out;
  report["estimator_kernels"] = dense_kernels().isa;  // same seed, same kernels: the same session
  print_report(report, o.json);
  return 0;
}

// A resumed session keeps the settings it was started with. A flag given with --resume that says
// otherwise (another recording was meant, say) is refused rather than ignored; the same command
// line as the first run is welcome (scripts/sweep repeats it).
void check_flags_agree_with(const SimOptions& o, const SessionRecord& s) {
  const auto given = [&](const char* flag) { return o.cli->count(flag) > 0; };
  const auto refuse = [&](const std::string& flag, const std::string& recorded) {
    throw UsageError(flag + " disagrees with " + o.out + ", which was started with " + recorded +
                     " (a resumed session keeps its settings)");
  };
  if (!o.task.empty() && o.task != s.task) refuse("--task " + o.task, "task " + s.task);
  if (given("--seed") && o.seed != s.seed)
    refuse("--seed " + std::to_string(o.seed), "seed " + std::to_string(s.seed));
  if (given("--participant") && o.participant != s.participant)
    refuse("--participant " + std::to_string(o.participant),
           "participant " + std::to_string(s.participant));
  if (given("--order") && o.order != s.phase_order)
    refuse("--order " + o.order, "order " + s.phase_order);
  const nlohmann::json& source = s.source;
  if (given("--user") && source.is_object() && o.user != source.value("profile", ""))
    refuse("--user " + o.user, "user " + source.value("profile", "?"));
  if (given("--user-intuitive-angle") && source.is_object() &&
      o.intuitive_angle != source.value("intuitive_angle", 0.0))
    refuse(
        "--user-intuitive-angle " + o.cli->get_option("--user-intuitive-angle")->as<std::string>(),
        "angle " + source.value("intuitive_angle", nlohmann::json()).dump());
  if (!o.config.empty()) {
    // Threads change how fast a block is scored, never its score: they may differ.
    nlohmann::json wanted = to_json(load_study_config(o.config));
    nlohmann::json recorded = s.config;
    wanted.erase("threads");
    if (recorded.is_object()) recorded.erase("threads");
    if (wanted != recorded) refuse("--config " + o.config, "another config");
  }
}

int run_sim(const SimOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  if (o.out.empty()) throw UsageError("--out: an empty path");
  require_file_or_nothing_at("--out", o.out);
  const bool exists = std::filesystem::exists(o.out);
  if (o.resume && exists) {
    const SessionRecord recorded = Recorder::open_to_read(o.out).session();
    check_flags_agree_with(o, recorded);
    if (recorded.status == "finished")  // said before its log is opened, which would make one
      throw UsageError("recording " + o.out + " is already finished");
    const std::unique_ptr<CommandSource> source = source_from(recorded.source);
    SessionLog log(o.out);
    const std::unique_ptr<StudySession> session = StudySession::resume(o.out, *source);
    session->set_between_block_pauses(o.pauses);
    warn_if_disk_is_nearly_full(o.out, session->setup().config.task, false);
    spdlog::info("resuming {} with the settings it was started with", o.out);
    return finish_sim(o, *session, start);
  }
  if (exists && !o.force)
    throw UsageError("--out " + o.out +
                     " exists; pass --resume to continue it or --force to replace it");
  if (!o.force) require_new_recording_path(o.out);
  require_folder_of("--out", o.out);
  // Everything a new session is made of is checked before its log file is opened, so that bad
  // input leaves no file behind.
  SessionSetup setup;
  setup.config = o.config.empty() ? default_study_config(o.task.empty() ? "cursor" : o.task)
                                  : load_study_config(o.config);
  if (!o.task.empty() && setup.config.task != o.task)
    throw UsageError("--task " + o.task + " disagrees with the task of " + o.config + " (" +
                     setup.config.task + ")");
  // Threads change how fast a block is scored, never its score, so sweeps may pick them.
  if (o.threads >= 0) setup.config.threads = o.threads;
  const std::string task = setup.config.task;
  if (task != "cursor" && o.cli->count("--user-intuitive-angle"))
    throw UsageError("--user-intuitive-angle is for the cursor task (this session's is " + task +
                     ")");
  const std::string user = o.user.empty() ? (task == "cursor" ? "adaptive" : "pilot") : o.user;
  setup.seed = o.seed;
  setup.participant = o.participant;
  setup.phase_order = o.order;
  setup.between_block_pauses = o.pauses;
  const std::uint64_t user_seed = o.seed * 1000003 + 17;
  setup.source = sim_source_description(task, user, o.intuitive_angle, user_seed);
  const std::unique_ptr<CommandSource> source =
      make_sim_source(task, user, o.intuitive_angle, user_seed);
  // Claimed before an old recording is removed, so that no other session slips in between.
  RecordingLock lock(o.out);
  if (o.force) remove_recording(o.out);  // and the WAL of one deleted without it
  SessionLog log(o.out);
  if (o.resume) spdlog::info("{} does not exist yet: starting it", o.out);
  warn_if_disk_is_nearly_full(o.out, task, false);
  const std::unique_ptr<StudySession> session =
      StudySession::create(std::move(lock), o.out, setup, *source);
  spdlog::info("session {}: task {}, user {}, order {}, seed {}", o.out, task, user,
               session->setup().phase_order, o.seed);
  return finish_sim(o, *session, start);
}
}  // namespace

Subcommand add_sim_command(CLI::App& app) {
  auto o = std::make_shared<SimOptions>();
  CLI::App* sub =
      app.add_subcommand("sim", "Run a whole study session headless with a simulated user");
  sub->add_option("--task", o->task, "cursor or lander")
      ->check(CLI::IsMember({"cursor", "lander"}));
  sub->add_option(
      "--user", o->user,
      "Simulated user: cursor adaptive|novice|expert|random|oracle (default adaptive), lander "
      "pilot|oracle (default pilot)");
  sub->add_option("--user-intuitive-angle", o->intuitive_angle,
                  "Cursor: the rotation (rad) the user operates effortlessly")
      ->check(angle_range());
  auto* participant =
      sub->add_option("--participant", o->participant, "Participant number (even: AB, odd: BA)")
          ->check(CLI::Range(0, 1000000));
  sub->add_option("--order", o->order, "Phase order, overriding the participant's")
      ->check(CLI::IsMember({"AB", "BA"}))
      ->excludes(participant);
  sub->add_option("--config", o->config, "Study config (JSON); default: the task's paper protocol");
  sub->add_option("--seed", o->seed, "Session seed")->check(kUnsigned64);
  sub->add_option("--threads", o->threads,
                  "Scoring threads for a new session, overriding the config's (0: all cores; never "
                  "more than the cores)")
      ->check(CLI::Range(0, 256));
  sub->add_option("--out", o->out, "Recording to write (.sqlite)")->required();
  CLI::Option* resume = sub->add_flag("--resume", o->resume,
                                      "Continue the recording from its last committed episode");
  sub->add_flag("--force", o->force, "Replace an existing recording")->excludes(resume);
  sub->add_flag(
      "--with-pauses", o->pauses,
      "Show the between-block screen to the simulated user too, recording the wait beyond it");
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  o->cli = sub;
  return {sub, [o] { return run_sim(*o); }};
}

}  // namespace mimi
