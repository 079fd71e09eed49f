// Where commands come from: a simulated user, a device the app feeds (mouse, keyboard, webcam),
// or a recording being replayed. The runner asks for one command per step.
#pragma once

#include <Eigen/Core>
#include <array>
#include <functional>
#include <memory>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <vector>

#include "engine/cursor_user.h"
#include "engine/interface.h"
#include "engine/lander_user.h"
#include "engine/questionnaire.h"
#include "engine/task.h"

namespace mimi {

// What a simulated user remembers of a phase when answering (rewards of its episodes, in order).
struct PhaseExperience {
  std::string task;
  std::vector<double> true_rewards;
};

class CommandSource {
 public:
  virtual ~CommandSource() = default;
  virtual std::string name() const = 0;
  virtual void begin_episode() {}
  virtual Eigen::VectorXd command(const Task& task, const Interface& iface) = 0;
  // What the device read with the last command, when it reads more than the command (the
  // webcam: the hand's landmarks); recorded with the step. Null by default.
  virtual nlohmann::json device_reading() const { return nullptr; }
  // After the step: the task moved from state_before under command.
  virtual void observe(const Task& /*task*/, const Eigen::VectorXd& /*state_before*/,
                       const Eigen::VectorXd& /*command*/, const Eigen::VectorXd& /*action*/) {}
  // Just before the runner commits an episode: make lasting whatever its steps' readings name
  // outside the recording (the webcam's kept video frames), so that a power cut cannot leave a
  // committed step naming a lost frame.
  virtual void before_commit() {}
  // Whatever the next commands depend on, for resuming a session exactly.
  virtual nlohmann::json save_state() const { return nullptr; }
  virtual void load_state(const nlohmann::json& /*state*/) {}
  // Simulated users answer for themselves; a person answers in the app (nullopt here).
  virtual std::optional<QuestionnaireAnswers> answer_questionnaire(const PhaseExperience&) {
    return std::nullopt;
  }
  // True when commands come without a person (the runner then never sleeps).
  virtual bool simulated() const { return false; }
};

// A simulated cursor user (engine/cursor_user.h).
class CursorSimSource final : public CommandSource {
 public:
  CursorSimSource(const std::string& profile, double intuitive_angle, std::uint64_t seed);
  std::string name() const override { return "sim:" + user_.profile().name; }
  void begin_episode() override { user_.begin_episode(); }
  Eigen::VectorXd command(const Task& task, const Interface& iface) override;
  void observe(const Task& task, const Eigen::VectorXd& state_before, const Eigen::VectorXd&,
               const Eigen::VectorXd&) override;
  nlohmann::json save_state() const override { return user_.save(); }
  void load_state(const nlohmann::json& state) override { user_.load(state); }
  std::optional<QuestionnaireAnswers> answer_questionnaire(const PhaseExperience& phase) override;
  bool simulated() const override { return true; }

 private:
  CursorUser user_;
};

// A simulated lander user (engine/lander_user.h).
class LanderSimSource final : public CommandSource {
 public:
  LanderSimSource(const std::string& profile, std::uint64_t seed);
  std::string name() const override { return "sim:" + user_.profile().name; }
  Eigen::VectorXd command(const Task& task, const Interface& iface) override;
  void observe(const Task&, const Eigen::VectorXd&, const Eigen::VectorXd& command,
               const Eigen::VectorXd& action) override;
  nlohmann::json save_state() const override { return user_.save(); }
  void load_state(const nlohmann::json& state) override { user_.load(state); }
  std::optional<QuestionnaireAnswers> answer_questionnaire(const PhaseExperience& phase) override;
  bool simulated() const override { return true; }

 private:
  LanderUser user_;
};

// A device the app feeds from its own thread (mouse, keyboard, webcam): the runner reads the
// latest command at each step, with the reading that came with it. The app may also keep a
// device state in the recording (the webcam's calibrated range), which comes back on resume.
class LatestCommandSource final : public CommandSource {
 public:
  LatestCommandSource(std::string name, int dim)
      : name_(std::move(name)), latest_(Eigen::VectorXd::Zero(dim)) {}
  std::string name() const override { return name_; }
  // A command of the wrong size or with a NaN/Inf is ignored (the last one holds).
  void set(const Eigen::VectorXd& command, nlohmann::json reading = nullptr);
  Eigen::VectorXd command(const Task&, const Interface&) override;
  nlohmann::json device_reading() const override;

  void set_device_state(nlohmann::json state);
  nlohmann::json save_state() const override;
  void load_state(const nlohmann::json& state) override { set_device_state(state); }

  // What before_commit() does (the app's device syncs its files); empty: nothing. Setting it
  // waits for a call in progress, so the device may clear it before it goes away.
  void set_before_commit(std::function<void()> hook);
  void before_commit() override;

 private:
  std::string name_;
  std::mutex hook_mutex_;
  std::function<void()> before_commit_;
  mutable std::mutex mutex_;
  Eigen::VectorXd latest_;
  nlohmann::json reading_, taken_reading_, state_;
};

// Plays back recorded commands, episode by episode; zeros once an episode's commands run out.
class ReplaySource final : public CommandSource {
 public:
  explicit ReplaySource(std::vector<Eigen::MatrixXd> episodes) : episodes_(std::move(episodes)) {}
  std::string name() const override { return "replay"; }
  void begin_episode() override;
  Eigen::VectorXd command(const Task& task, const Interface& iface) override;
  bool simulated() const override { return true; }

 private:
  std::vector<Eigen::MatrixXd> episodes_;  // steps x dim each
  int episode_ = -1;
  int step_ = 0;
};

// The simulated user of a task: cursor profiles adaptive|novice|expert|random|oracle, lander
// pilot|oracle. Throws std::invalid_argument for an unknown task or profile.
std::unique_ptr<CommandSource> make_sim_source(const std::string& task, const std::string& profile,
                                               double intuitive_angle, std::uint64_t seed);

}  // namespace mimi
