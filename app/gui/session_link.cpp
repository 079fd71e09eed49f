#include "app/gui/session_link.h"

#include <algorithm>

namespace mimi {

void SessionLink::attach(StudySession& session) {
  session.set_participant(this);
  session.on_progress = [this](const SessionProgress& p) {
    std::lock_guard lock(mutex_);
    set_stage_locked(p);
  };
  session.on_step = [this](const Task& task, const StepRecord& step) {
    // What the participant sees: the command's arrow, not the action's (the angle between the
    // two is the interface's rotation). Built outside the lock.
    Scene scene = task.scene(step.command, Eigen::VectorXd::Zero(step.action.size()));
    std::lock_guard lock(mutex_);
    view_.scene = std::move(scene);
    view_.command = step.command;
    view_.action = step.action;
    view_.episode_steps = task.steps();
  };
  session.on_block = [this](const BlockRecord& block) {
    std::lock_guard lock(mutex_);
    if (!blocks_.empty() && blocks_.back().id == block.id)
      blocks_.back() = block;
    else
      blocks_.push_back(block);
    ++view_.blocks_version;
  };
}

void SessionLink::set_stage_locked(const SessionProgress& p) {
  const bool new_stage =
      !view_.started || p.stage != view_.progress.stage || p.block != view_.progress.block;
  if (new_stage) stage_start_ = Clock::now();
  if (p.stage == SessionStage::kEpisode && p.episodes_done != view_.progress.episodes_done) {
    view_.scene = {};  // a new episode: its first state arrives with the first step
    view_.episode_steps = 0;
  }
  view_.progress = p;
  view_.started = true;
}

LiveView SessionLink::snapshot() const {
  std::lock_guard lock(mutex_);
  LiveView v = view_;
  const Clock::time_point now = Clock::now();
  v.stage_seconds = std::chrono::duration<double>(now - stage_start_).count();
  if (v.waiting_for == "rest")
    v.rest_seconds_left = std::max(0.0, std::chrono::duration<double>(rest_ends_ - now).count());
  return v;
}

bool SessionLink::blocks_if_newer(long& version, std::vector<BlockRecord>& out) const {
  std::lock_guard lock(mutex_);
  if (version == view_.blocks_version) return false;
  version = view_.blocks_version;
  out = blocks_;
  return true;
}

void SessionLink::participant_ready() {
  std::lock_guard lock(mutex_);
  if (view_.waiting_for == "instructions" ||
      (view_.waiting_for == "rest" && Clock::now() >= rest_ends_))
    gate_open_ = true;
  changed_.notify_all();
}

void SessionLink::submit(const QuestionnaireAnswers& answers) {
  std::lock_guard lock(mutex_);
  if (view_.waiting_for != "questionnaire") return;
  answers_ = answers;
  gate_open_ = true;
  changed_.notify_all();
}

void SessionLink::abort() {
  std::lock_guard lock(mutex_);
  aborted_ = true;
  changed_.notify_all();
}

void SessionLink::ended(bool finished, const std::string& error) {
  std::lock_guard lock(mutex_);
  view_.ended = true;
  view_.finished = finished;
  view_.error = error;
  view_.waiting_for.clear();
}

bool SessionLink::wait_gate(std::unique_lock<std::mutex>& lock, double auto_seconds) {
  gate_open_ = false;
  const auto opened = [this] { return gate_open_ || aborted_; };
  if (auto_seconds > 0 && view_.waiting_for != held_gate_)
    changed_.wait_for(lock, std::chrono::duration<double>(auto_seconds), opened);
  else
    changed_.wait(lock, opened);
  view_.waiting_for.clear();
  view_.prefill.reset();
  return !aborted_;
}

bool SessionLink::instructions(const std::string& phase) {
  std::unique_lock lock(mutex_);
  view_.waiting_for = "instructions";
  view_.gate_phase = phase;
  return wait_gate(lock, auto_seconds_);
}

bool SessionLink::rest(double min_seconds) {
  std::unique_lock lock(mutex_);
  view_.waiting_for = "rest";
  rest_ends_ = Clock::now() + std::chrono::duration_cast<Clock::duration>(
                                  std::chrono::duration<double>(min_seconds));
  // A simulated participant rests as long as a person must.
  return wait_gate(lock, auto_seconds_ > 0 ? std::max(auto_seconds_, min_seconds) : 0.0);
}

std::optional<QuestionnaireAnswers> SessionLink::questionnaire(
    const std::string& phase, const std::optional<QuestionnaireAnswers>& prefill) {
  std::unique_lock lock(mutex_);
  view_.waiting_for = "questionnaire";
  view_.gate_phase = phase;
  view_.prefill = prefill;
  answers_ = prefill.value_or(QuestionnaireAnswers{});
  if (!wait_gate(lock, auto_seconds_)) return std::nullopt;
  return answers_;
}

}  // namespace mimi
