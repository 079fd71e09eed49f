#include "engine/study_session.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstring>
#include <future>
#include <stdexcept>
#include <thread>

#include "engine/episode_data.h"
#include "engine/stats.h"
#include "estimator/dense.h"
#include "estimator/multi_seed.h"
#include "optimizer/bayes_optimizer.h"

namespace mimi {

namespace {
constexpr const char* kKernelsTag = ", estimator kernels ";
using Clock = std::chrono::steady_clock;

// Independent streams from one session seed: splitmix64 over (seed, purpose, index).
std::uint64_t derive_seed(std::uint64_t seed, std::uint64_t purpose, std::uint64_t index) {
  std::uint64_t z = seed ^ (purpose * 0x9E3779B97F4A7C15ull) ^ (index * 0xBF58476D1CE4E5B9ull);
  z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
  z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
  return z ^ (z >> 31);
}
enum Purpose : std::uint64_t { kEpisode = 1, kRandomInterface = 2, kEstimator = 3, kOptimizer = 4 };

double seconds_since(Clock::time_point start) {
  return std::chrono::duration<double>(Clock::now() - start).count();
}

double unix_seconds() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

// What the worker hands back for a finished block: its score, or why it has none.
struct BlockOutcome {
  std::optional<double> mi, mi_std;
  std::string unscored_why;
};

// A block too short to score (one short episode a block, say), one whose data the estimator cannot
// take (a command too large for its float) or one on which every estimator seed diverged gets no
// score, and the session goes on: phase B's GP is not told of it.
BlockOutcome score_block(const Task& task, const StudyConfig& config,
                         const std::vector<EpisodeRecord>& episodes, std::uint64_t seed) {
  TransitionSet transitions;
  try {
    transitions = build_transitions(to_episode_data(task, episodes), parse_delta(config.delta));
  } catch (const std::invalid_argument& e) {
    return {std::nullopt, std::nullopt,
            std::string("the block's data cannot be scored: ") + e.what()};
  }
  EstimatorConfig estimator;
  estimator.steps = config.estimator_steps;
  const long n_val = validation_size(transitions.size(), estimator.train_fraction);
  if (n_val < estimator.min_validation_samples || transitions.size() - n_val < 2)
    return {std::nullopt, std::nullopt,
            "too few samples to score: " + std::to_string(transitions.size()) +
                " transitions give " + std::to_string(n_val) + " for validation, " +
                std::to_string(estimator.min_validation_samples) + " are needed"};
  const MultiSeedResult r = score_seeds(transitions, estimator, config.estimator_seeds, seed,
                                        resolve_threads(config.threads));
  if (!std::isfinite(r.mean))
    return {std::nullopt, std::nullopt, "every estimator seed diverged on this block"};
  return {r.mean, r.std, ""};
}
}  // namespace

std::vector<PlannedBlock> plan_blocks(const StudyConfig& config, const std::string& phase_order) {
  std::vector<PlannedBlock> plan;
  if (config.practice_episodes > 0) plan.push_back({"practice", 0, config.practice_episodes});
  for (char phase : phase_order) {
    const int n = phase == 'A' ? config.phase_a_interfaces : config.phase_b_interfaces;
    for (int i = 0; i < n; ++i)
      plan.push_back({std::string(1, phase), i, config.episodes_per_block});
  }
  return plan;
}

bool rest_after(const StudyConfig& config, const std::vector<PlannedBlock>& plan, std::size_t k) {
  if (config.rest_every_blocks <= 0 || plan[k].phase == "practice") return false;
  if (k + 1 == plan.size() || plan[k + 1].phase != plan[k].phase) return false;  // a phase ends
  const auto studied = std::count_if(plan.begin(), plan.begin() + static_cast<long>(k) + 1,
                                     [](const PlannedBlock& b) { return b.phase != "practice"; });
  return studied % config.rest_every_blocks == 0;
}

StudySession::StudySession(RecordingLock lock, Recorder recorder, SessionSetup setup,
                           CommandSource& source)
    : lock_(std::move(lock)),
      recorder_(std::move(recorder)),
      setup_(std::move(setup)),
      source_(source),
      task_(make_task(setup_.config.task)),
      interface_(make_task_interface(setup_.config.task)),
      plan_(plan_blocks(setup_.config, setup_.phase_order)) {
  for (const PlannedBlock& b : plan_) episodes_total_ += b.episodes;
  // The recording's file as it is now: moved or replaced later, or its lock taken, the session
  // writes no more.
  if (const std::string lost = lock_.check(); !lost.empty()) throw RecordingWriteError(lost);
  recorder_.set_write_guard([this] {
    if (const std::string lost = lock_.check(); !lost.empty())
      throw RecordingWriteError(lost + ": the session stops before it writes more, so that no " +
                                "second session writes beside it");
  });
}

std::unique_ptr<StudySession> StudySession::create(const std::string& path, SessionSetup setup,
                                                   CommandSource& source) {
  return create(RecordingLock(path), path, std::move(setup), source);
}

std::string recorded_kernels(const Recorder& recorder) {
  for (const EventRecord& e : recorder.event_records()) {
    if (e.kind != "start") continue;
    const std::size_t at = e.detail.find(kKernelsTag);
    return at == std::string::npos ? "" : e.detail.substr(at + std::strlen(kKernelsTag));
  }
  return "";
}

std::unique_ptr<StudySession> StudySession::create(RecordingLock lock, const std::string& path,
                                                   SessionSetup setup, CommandSource& source) {
  if (setup.phase_order.empty()) setup.phase_order = phase_order(setup.config, setup.participant);
  if (setup.phase_order != "AB" && setup.phase_order != "BA")
    throw std::invalid_argument("phase order must be AB or BA, got '" + setup.phase_order + "'");
  make_task_interface(setup.config.task)->set_params(setup.config.practice_params);  // validates
  SessionRecord s;
  s.task = setup.config.task;
  s.config = to_json(setup.config);
  s.seed = setup.seed;
  s.participant = setup.participant;
  s.phase_order = setup.phase_order;
  s.source = setup.source;
  s.app_version = MIMI_ENGINE_VERSION;
  Recorder recorder = Recorder::create(path, s);
  recorder.add_event("start", "source " + source.name() + kKernelsTag + dense_kernels().isa);
  return std::unique_ptr<StudySession>(
      new StudySession(std::move(lock), std::move(recorder), std::move(setup), source));
}

std::unique_ptr<StudySession> StudySession::resume(const std::string& path, CommandSource& source) {
  RecordingLock lock(path);
  Recorder recorder = Recorder::open(path);
  const SessionRecord s = recorder.session();
  if (s.status == "finished")
    throw std::invalid_argument("recording " + path + " is already finished");
  SessionSetup setup;
  setup.config = parse_study_config(s.config, path + " (session config)");
  if (setup.config.task != s.task)
    throw std::invalid_argument("recording " + path +
                                " is damaged: its session config is for the " + setup.config.task +
                                " task, its session for the " + s.task);
  setup.seed = s.seed;
  setup.participant = s.participant;
  setup.phase_order = s.phase_order;
  setup.source = s.source;
  // The estimator's kernels differ per CPU in their last bits, and so would the scores and the
  // proposals after this point: said, since such a resume no longer ends as one run would have.
  const std::string recorded = recorded_kernels(recorder), used = dense_kernels().isa;
  if (!recorded.empty() && recorded != used)
    spdlog::warn(
        "recording {} was scored with the {} estimator kernels and this run has {}: its "
        "scores and proposals from here on will not be those of an uninterrupted run "
        "(MIMI_ISA={} picks the recording's, where this CPU runs them)",
        path, recorded, used, recorded);
  // Still "running" in its file: the run before ended without a word (a kill, a crash, a power
  // cut), which only this resume can record, with when it last wrote.
  if (s.status == "running") {
    std::string last = s.started_at, last_kind;
    for (const EventRecord& e : recorder.event_records()) {
      last = std::max(last, e.time);
      last_kind = e.kind;
    }
    for (const BlockRecord& b : recorder.blocks())
      for (const EpisodeRecord& e : recorder.episodes(b.id, false))
        last = std::max(last, e.ended_at);
    const std::string how = last_kind == "error"
                                ? "on the error recorded before this"
                                : "without ending the session (killed, a crash or a power cut)";
    recorder.add_event("interrupted", "the run before stopped " + how +
                                          " after its last record at " + last +
                                          "; an episode then in progress is not recorded");
  }
  recorder.set_status("running");
  recorder.add_event("resume", "source " + source.name() + kKernelsTag + used);
  return std::unique_ptr<StudySession>(
      new StudySession(std::move(lock), std::move(recorder), std::move(setup), source));
}

BlockRecord StudySession::open_block(std::size_t k, const std::vector<BlockRecord>& done) {
  const PlannedBlock& p = plan_[k];
  const StudyConfig& c = setup_.config;
  BlockRecord b;
  b.phase = p.phase;
  b.phase_index = p.phase_index;
  const auto start = Clock::now();
  const ParamSpace& space = interface_->space();
  if (p.phase == "practice") {
    b.params = c.practice_params;
    b.acquisition = "fixed";
  } else if (p.phase == "A") {
    Rng rng(derive_seed(setup_.seed, kRandomInterface, p.phase_index));
    Eigen::VectorXd u(space.size());
    for (int i = 0; i < u.size(); ++i) u[i] = rng.uniform();
    b.params = space.from_unit(u);
    b.acquisition = "random";
  } else {
    // Phase B: a fresh optimizer for its first block, else the previous B block's optimizer told
    // that block's score. Only phase B's own observations feed its GP.
    std::optional<BayesOptimizer> opt;
    if (p.phase_index == 0) {
      BayesOptions o;
      o.acquisition = parse_acquisition_choice(c.acquisition);
      o.n_initial = c.n_initial;
      o.seed = derive_seed(setup_.seed, kOptimizer, 0);
      opt.emplace(space, o);
    } else {
      const BlockRecord& prev = done.back();
      if (prev.phase != "B" || !prev.true_reward)
        throw std::logic_error("phase B block without a finished predecessor");
      opt.emplace(BayesOptimizer::from_json(prev.optimizer_state));
      if (prev.mi) opt->tell(prev.params, *prev.mi);  // an unscored block tells it nothing
    }
    const Proposal proposal = opt->ask();
    b.params = proposal.params;
    b.acquisition = proposal.acquisition;
    b.predicted_mean = proposal.predicted_mean;
    b.predicted_std = proposal.predicted_std;
    b.optimizer_state = opt->to_json();
  }
  b.proposal_seconds = seconds_since(start);
  b.id = recorder_.add_block(b);
  return b;
}

EpisodeRecord StudySession::run_episode(const BlockRecord& block, int index) {
  EpisodeRecord e;
  e.block_id = block.id;
  e.index = index;
  e.seed =
      derive_seed(setup_.seed, kEpisode, static_cast<std::uint64_t>(block.id) * 100000 + index);
  e.started_at = utc_now();
  task_->reset(e.seed);
  e.goal = task_->goal();
  source_.begin_episode();
  const bool realtime = !source_.simulated() || setup_.paced;
  const auto period = std::chrono::milliseconds(setup_.config.step_period_ms);
  auto next_tick = Clock::now();
  while (!task_->done()) {
    if (realtime) {
      while (paused_ && !abort_) {
        // A pause may last (a camera that failed, a participant away): what it posts is
        // recorded now, not when the episode is committed, so a kill meanwhile loses none of it.
        flush_events();
        std::this_thread::sleep_for(std::chrono::milliseconds(10));
      }
      std::this_thread::sleep_until(next_tick);
      // More than a step late (after a pause, or a stall): the clock starts again from now, so
      // the missed steps are not taken in one burst with the command held at that moment.
      if (Clock::now() - next_tick > period) next_tick = Clock::now();
      next_tick += period;
    }
    if (abort_) break;
    StepRecord s;
    s.t = task_->steps();
    s.wall_time = unix_seconds();
    s.state = task_->state();
    s.command = source_.command(*task_, *interface_);
    s.device = source_.device_reading();
    s.action = interface_->act(s.command);
    task_->step(s.action);
    source_.observe(*task_, s.state, s.command, s.action);
    if (on_step) on_step(*task_, s);
    e.steps.push_back(std::move(s));
  }
  e.final_state = task_->state();
  e.length = task_->steps();
  e.success = task_->success();
  e.true_reward = e.length > 0 ? task_->true_reward() : 0.0;
  e.source_state = source_.save_state();
  e.ended_at = utc_now();
  return e;
}

const char* stage_name(SessionStage stage) {
  switch (stage) {
    case SessionStage::kInstructions:
      return "instructions";
    case SessionStage::kEpisode:
      return "episode";
    case SessionStage::kBetweenBlocks:
      return "between_blocks";
    case SessionStage::kRest:
      return "rest";
    case SessionStage::kQuestionnaire:
      return "questionnaire";
    case SessionStage::kFinished:
      return "finished";
    case SessionStage::kAborted:
      return "aborted";
  }
  return "?";
}

void StudySession::report(std::size_t block, SessionStage stage, bool next_ready) {
  if (!on_progress) return;
  SessionProgress p;
  p.episodes_done = episodes_done_;
  p.episodes_total = episodes_total_;
  p.block = static_cast<int>(block);
  p.blocks_total = static_cast<int>(plan_.size());
  p.stage = stage;
  p.next_ready = next_ready;
  if (block < plan_.size()) {
    p.phase = plan_[block].phase;
    p.phase_block = plan_[block].phase_index;
    for (const PlannedBlock& b : plan_) p.phase_blocks += b.phase == p.phase;
  }
  on_progress(p);
}

bool StudySession::finish_phase(std::size_t k, const std::string& phase) {
  if (!setup_.config.questionnaire || phase == "practice") return true;
  for (const QuestionnaireRecord& q : recorder_.questionnaires())
    if (q.phase == phase) return true;  // answered before a resume
  report(k, SessionStage::kQuestionnaire);
  PhaseExperience experience{setup_.config.task, {}};
  for (const BlockRecord& b : recorder_.blocks())
    if (b.phase == phase)
      for (const EpisodeRecord& e : recorder_.episodes(b.id, false))
        experience.true_rewards.push_back(e.true_reward);
  std::optional<QuestionnaireAnswers> answers = source_.answer_questionnaire(experience);
  if (gate_) answers = gate_->questionnaire(phase, answers);
  if (abort_) return false;
  if (answers) {
    const ParticipantTexts& t = setup_.config.texts;
    recorder_.add_questionnaire(
        {phase,
         {answers->likert.begin(), answers->likert.end()},
         answers->strategy,
         {t("likert_1"), t("likert_2"), t("likert_3"), t("likert_4"), t("strategy_question")}});
    spdlog::info("the questionnaire of phase {} is answered: {} {} {} {}", phase,
                 answers->likert[0], answers->likert[1], answers->likert[2], answers->likert[3]);
  }
  return true;
}

void StudySession::set_paused(bool paused, PausedBy by) {
  if (paused_.exchange(paused) == paused) return;
  if (paused) paused_by_ = by;
  const char* const who = by == PausedBy::kCamera          ? "by the camera"
                          : by == PausedBy::kWindowClose   ? "by the close question"
                          : by == PausedBy::kAbortQuestion ? "by the abort question"
                          : by == PausedBy::kDisplay       ? "by losing the participant's display"
                                                           : "by the experimenter";
  spdlog::info("session {} {}", paused ? "paused" : "resumed", who);
  post_event(paused ? "pause" : "resume", who);
}

void StudySession::post_event(const std::string& kind, const std::string& detail) {
  std::lock_guard lock(events_mutex_);
  posted_events_.push_back({utc_now(), kind, detail});
}

void StudySession::flush_events() {
  std::vector<EventRecord> events;
  {
    std::lock_guard lock(events_mutex_);
    events.swap(posted_events_);
  }
  for (const EventRecord& e : events) recorder_.add_event(e.kind, e.detail, e.time);
}

bool StudySession::abort_session(std::size_t block, const std::string& where) {
  flush_events();
  recorder_.add_event("abort", where);
  recorder_.set_status("aborted");
  spdlog::warn("the session is stopped {}: {} episodes recorded in {}, which can be resumed", where,
               episodes_done_, recorder_.path());
  report(block, SessionStage::kAborted);
  return false;
}

bool StudySession::run() {
  try {
    const bool finished = run_protocol();
    if (const std::string why = recorder_.merge_wal(); !why.empty())
      spdlog::warn(
          "{} alone does not hold the whole session ({}): keep its -wal file beside it, "
          "and copy or move the two together",
          recorder_.path(), why);
    return finished;
  } catch (const std::exception& e) {
    try {  // a full disk may be why it stopped: then the log alone says so
      flush_events();
      recorder_.add_event("error", e.what());
    } catch (const std::exception&) {
    }
    throw;
  }
}

bool StudySession::run_protocol() {
  std::vector<BlockRecord> recorded = recorder_.blocks();
  if (recorded.size() > plan_.size())
    throw std::invalid_argument("recording has more blocks than its protocol");
  std::vector<BlockRecord> done;  // blocks opened so far, in order
  // A resumed source continues from the last committed episode.
  for (auto it = recorded.rbegin(); it != recorded.rend(); ++it) {
    const auto episodes = recorder_.episodes(it->id, false);
    if (episodes.empty()) continue;
    try {
      source_.load_state(episodes.back().source_state);
    } catch (const nlohmann::json::exception&) {  // null, or a field of the wrong type
      throw std::invalid_argument("recording " + recorder_.path() +
                                  " is damaged: its episodes.source_state of episode " +
                                  std::to_string(episodes.back().id) + " cannot be restored");
    }
    break;
  }
  bool instructed = false;  // the instructions of the phase being run were shown in this run
  for (std::size_t k = 0; k < plan_.size(); ++k) {
    BlockRecord block;
    std::vector<EpisodeRecord> episodes;
    if (k < recorded.size()) {
      block = recorded[k];
      if (block.phase != plan_[k].phase || block.phase_index != plan_[k].phase_index)
        throw std::invalid_argument("recording's block " + std::to_string(block.id) +
                                    " does not match its protocol");
      if (block.params.size() != interface_->space().size())
        throw std::invalid_argument(
            "recording " + recorder_.path() + " is damaged: its block " + std::to_string(block.id) +
            " has " + std::to_string(block.params.size()) + " params, its interface " +
            std::to_string(interface_->space().size()));
      episodes = recorder_.episodes(block.id, true);
      // The episodes run next are numbered on from the count: a gap would clash with a later one.
      for (std::size_t i = 0; i < episodes.size(); ++i)
        if (episodes[i].index != static_cast<int>(i))
          throw std::invalid_argument("recording " + recorder_.path() + " is damaged: its block " +
                                      std::to_string(block.id) + " lacks episode " +
                                      std::to_string(i) + " (episodes.idx goes on at " +
                                      std::to_string(episodes[i].index) + ")");
    } else {
      block = open_block(k, done);
    }
    episodes_done_ += static_cast<int>(episodes.size());
    interface_->set_params(block.params);
    if (on_block) on_block(block);
    if (k > 0 && plan_[k - 1].phase != plan_[k].phase) instructed = false;

    const int remaining = plan_[k].episodes - static_cast<int>(episodes.size());
    const bool run_now = remaining > 0;  // a block a resumed run finds complete gets no rest
    if (remaining > 0 && gate_ && !instructed) {
      report(k, SessionStage::kInstructions);
      if (!gate_->instructions(block.phase) || abort_)
        return abort_session(k, "at the instructions of phase " + block.phase);
      instructed = true;
    }
    // A stage report says what comes now (the stream sends it as a marker): an episode only when
    // one follows; the report after a block's last episode is whatever comes next.
    if (run_now) report(k, SessionStage::kEpisode);
    for (int i = static_cast<int>(episodes.size()); i < plan_[k].episodes; ++i) {
      EpisodeRecord e = run_episode(block, i);
      if (abort_)
        return abort_session(k, "during block " + std::to_string(block.id) + ", its episode " +
                                    std::to_string(i + 1) + " of " +
                                    std::to_string(plan_[k].episodes) + " (not recorded)");
      source_.before_commit();
      recorder_.add_episode(e);
      flush_events();
      episodes.push_back(std::move(e));
      ++episodes_done_;
      if (i + 1 < plan_[k].episodes) report(k, SessionStage::kEpisode);
    }

    if (!block.true_reward && block.phase != "practice") {  // not scored yet (or tried)
      if (!score_finished_block(k, block, episodes))
        return abort_session(k, "between blocks after block " + std::to_string(block.id));
      if (on_block) on_block(block);
    }
    done.push_back(block);
    if (k + 1 == plan_.size() || plan_[k + 1].phase != block.phase) {
      if (!finish_phase(k, block.phase))
        return abort_session(k, "at the questionnaire of phase " + block.phase);
    } else if (gate_ && run_now && rest_after(setup_.config, plan_, k)) {
      report(k, SessionStage::kRest);
      const auto rest_start = Clock::now();
      if (!gate_->rest(setup_.config.rest_min_seconds) || abort_)
        return abort_session(k, "at the rest after block " + std::to_string(block.id));
      recorder_.add_event("rest", nlohmann::json({{"after_block", block.id},
                                                  {"seconds", seconds_since(rest_start)}})
                                      .dump());
    }
  }
  flush_events();
  recorder_.add_event("finish", std::to_string(episodes_done_) + " episodes");
  recorder_.set_status("finished");
  spdlog::info("the session is finished: {} episodes recorded in {}", episodes_done_,
               recorder_.path());
  report(plan_.size() - 1, SessionStage::kFinished);
  return true;
}

bool StudySession::score_finished_block(std::size_t k, BlockRecord& block,
                                        const std::vector<EpisodeRecord>& episodes) {
  // The worker scores the block while the between-block screen shows.
  const auto pause_start = Clock::now();
  const std::uint64_t estimator_seed = derive_seed(setup_.seed, kEstimator, block.id);
  auto outcome = std::async(std::launch::async, score_block, std::cref(*task_),
                            std::cref(setup_.config), std::cref(episodes), estimator_seed);
  const auto ready = [&] {
    return outcome.wait_for(std::chrono::seconds(0)) == std::future_status::ready;
  };
  const bool pausing = !source_.simulated() || setup_.paced || setup_.between_block_pauses;
  const double pause = pausing ? setup_.config.between_block_seconds : 0.0;
  report(k, SessionStage::kBetweenBlocks, false);
  bool reported_ready = false;
  const auto until = pause_start + std::chrono::duration<double>(pause);
  while (Clock::now() < until && !abort_) {
    if (!reported_ready && ready()) report(k, SessionStage::kBetweenBlocks, reported_ready = true);
    std::this_thread::sleep_for(std::chrono::milliseconds(5));
  }
  if (abort_) {
    outcome.wait();
    return false;
  }
  const auto wait_start = Clock::now();
  const BlockOutcome scored = outcome.get();
  // With a pause screen, the wait is what remained after it; without, the whole fit.
  const double waited = pausing ? seconds_since(wait_start) : seconds_since(pause_start);
  if (!reported_ready) report(k, SessionStage::kBetweenBlocks, true);
  std::vector<double> rewards;
  for (const EpisodeRecord& e : episodes) rewards.push_back(e.true_reward);
  recorder_.set_block_score(block.id, scored.mi, scored.mi_std, mean(rewards), waited);
  if (!scored.mi)
    recorder_.add_event("block_unscored",
                        nlohmann::json({{"block", block.id}, {"why", scored.unscored_why}}).dump());
  block.mi = scored.mi;
  block.mi_std = scored.mi_std;
  block.true_reward = mean(rewards);
  block.wait_seconds = waited;
  if (scored.mi)
    spdlog::info("block {} ({} {}): mi {:.3f} +- {:.3f}, true reward {:.4f}, waited {:.0f} ms",
                 block.id, block.phase, block.phase_index + 1, *scored.mi, *scored.mi_std,
                 mean(rewards), 1000 * waited);
  else
    spdlog::warn("block {} ({} {}) has no score ({}); true reward {:.4f}; the session goes on",
                 block.id, block.phase, block.phase_index + 1, scored.unscored_why, mean(rewards));
  return true;
}

}  // namespace mimi
