#include "engine/command_source.h"

#include <algorithm>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace mimi {

namespace {
int likert(double x) {
  return std::clamp(static_cast<int>(std::lround(1.0 + 6.0 * x)), 1, 7);
}

// A simulated user's answers from how well a phase went: performance in [0, 1] sets control and
// expectation; the change from the first to the second half sets both improvement items.
QuestionnaireAnswers answers_from(const std::vector<double>& performance,
                                  const std::string& strategy) {
  QuestionnaireAnswers a;
  a.strategy = strategy;
  if (performance.empty()) return a;
  const auto mean = [](auto begin, auto end) {
    return begin == end ? 0.0 : std::accumulate(begin, end, 0.0) / static_cast<double>(end - begin);
  };
  const double overall = mean(performance.begin(), performance.end());
  const auto half = performance.begin() + static_cast<long>(performance.size() / 2);
  const double trend = mean(half, performance.end()) - mean(performance.begin(), half);
  a.likert = {likert(overall), likert(0.9 * overall), likert(0.5 + trend),
              likert(0.5 + 0.8 * trend)};
  return a;
}
}  // namespace

CursorSimSource::CursorSimSource(const std::string& profile, double intuitive_angle,
                                 std::uint64_t seed)
    : user_(cursor_user_profile(profile), intuitive_angle, seed) {}

Eigen::VectorXd CursorSimSource::command(const Task& task, const Interface& iface) {
  if (!task.cursor()) throw std::logic_error("a cursor user needs the cursor task");
  return user_.command(*task.cursor(), iface.params()[0]);
}

void CursorSimSource::observe(const Task& task, const Eigen::VectorXd& state_before,
                              const Eigen::VectorXd&, const Eigen::VectorXd&) {
  user_.observe(state_before.head<2>(), task.state().head<2>());
}

std::optional<QuestionnaireAnswers> CursorSimSource::answer_questionnaire(
    const PhaseExperience& phase) {
  // The cursor's reward runs from -0.5 (never moving closer) to about -0.077 (the oracle).
  std::vector<double> performance;
  for (double r : phase.true_rewards)
    performance.push_back(std::clamp((r + 0.5) / 0.423, 0.0, 1.0));
  return answers_from(performance,
                      "I moved the mouse toward the target and corrected when the cursor drifted");
}

LanderSimSource::LanderSimSource(const std::string& profile, std::uint64_t seed)
    : user_(lander_user_profile(profile), seed) {}

Eigen::VectorXd LanderSimSource::command(const Task& task, const Interface& iface) {
  if (!task.lander()) throw std::logic_error("a lander user needs the lander task");
  const Eigen::VectorXd& p = iface.params();
  return user_.command(*task.lander(), Eigen::Map<const LanderUser::Matrix24>(p.data()).eval());
}

void LanderSimSource::observe(const Task&, const Eigen::VectorXd&, const Eigen::VectorXd& command,
                              const Eigen::VectorXd& action) {
  user_.observe(command.head<4>(), action.head<2>());
}

std::optional<QuestionnaireAnswers> LanderSimSource::answer_questionnaire(
    const PhaseExperience& phase) {
  return answers_from(phase.true_rewards,
                      "I pinched to fire the main engine and leaned my hand to steer");
}

void LatestCommandSource::set(const Eigen::VectorXd& command, nlohmann::json reading) {
  std::lock_guard lock(mutex_);
  if (command.size() != latest_.size() || !command.allFinite()) return;
  latest_ = command;
  reading_ = std::move(reading);
}

Eigen::VectorXd LatestCommandSource::command(const Task&, const Interface&) {
  std::lock_guard lock(mutex_);
  taken_reading_ = reading_;  // the reading of exactly this command, whatever comes meanwhile
  return latest_;
}

nlohmann::json LatestCommandSource::device_reading() const {
  std::lock_guard lock(mutex_);
  return taken_reading_;
}

void LatestCommandSource::set_device_state(nlohmann::json state) {
  std::lock_guard lock(mutex_);
  state_ = std::move(state);
}

nlohmann::json LatestCommandSource::save_state() const {
  std::lock_guard lock(mutex_);
  return state_;
}

void LatestCommandSource::set_before_commit(std::function<void()> hook) {
  std::lock_guard lock(hook_mutex_);
  before_commit_ = std::move(hook);
}

void LatestCommandSource::before_commit() {
  std::lock_guard lock(hook_mutex_);
  if (before_commit_) before_commit_();
}

void ReplaySource::begin_episode() {
  ++episode_;
  step_ = 0;
}

Eigen::VectorXd ReplaySource::command(const Task&, const Interface& iface) {
  if (episode_ < 0 || episode_ >= static_cast<int>(episodes_.size()) ||
      step_ >= episodes_[episode_].rows())
    return Eigen::VectorXd::Zero(iface.command_dim());
  return episodes_[episode_].row(step_++).transpose();
}

std::unique_ptr<CommandSource> make_sim_source(const std::string& task, const std::string& profile,
                                               double intuitive_angle, std::uint64_t seed) {
  if (task == "cursor") return std::make_unique<CursorSimSource>(profile, intuitive_angle, seed);
  if (task == "lander") return std::make_unique<LanderSimSource>(profile, seed);
  throw std::invalid_argument("unknown task '" + task + "' (expected cursor or lander)");
}

}  // namespace mimi
