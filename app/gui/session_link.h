// What the study's runner thread and the render loop share: a small locked copy of where the
// session is (stage, the task's scene, the blocks so far), and the participant gate through
// which the runner waits for the person's "Start" and questionnaire answers. The render loop
// never waits on the runner: it takes a snapshot each frame.
#pragma once

#include <chrono>
#include <condition_variable>
#include <mutex>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "engine/study_session.h"
#include "envs/scene.h"

namespace mimi {

// One frame's copy of the session (blocks are copied only when they changed).
struct LiveView {
  bool started = false;  // the runner reported at least once
  SessionProgress progress;
  Scene scene;  // the task after its latest step (or its first state)
  Eigen::VectorXd command, action;
  int episode_steps = 0;
  // The gate the runner waits in: "" (none), "instructions", "questionnaire" or "rest".
  std::string waiting_for, gate_phase;
  std::optional<QuestionnaireAnswers> prefill;
  bool ended = false, finished = false;
  std::string error;             // what stopped the runner, if it threw
  double stage_seconds = 0;      // time since the stage began
  double rest_seconds_left = 0;  // at a rest: until the participant may go on (rest_min_seconds)
  long blocks_version = 0;
};

class SessionLink final : public ParticipantGate {
 public:
  // auto_seconds > 0: a simulated participant; the gates pass by themselves after that long,
  // submitting the prefilled answers, except held_gate ("instructions", "questionnaire", "rest"),
  // which waits for participant_ready() or submit() as for a person. A screenshot of that screen
  // holds it so, since frames may come slower than the wall clock runs out.
  explicit SessionLink(double auto_seconds = 0.0, std::string held_gate = {})
      : auto_seconds_(auto_seconds), held_gate_(std::move(held_gate)) {}

  // Sets the session's callbacks to report here; call before the runner starts.
  void attach(StudySession& session);

  LiveView snapshot() const;
  // The blocks opened so far (scores filled in as they come), when newer than version.
  bool blocks_if_newer(long& version, std::vector<BlockRecord>& out) const;

  // From the render loop.
  void participant_ready();  // "Start" pressed on the instructions, or at a rest once it may end
  void submit(const QuestionnaireAnswers& answers);  // the questionnaire's answers
  void abort();                                      // unblocks the gates; the session aborts
  // From the runner thread, when run() returns or throws.
  void ended(bool finished, const std::string& error);

  bool instructions(const std::string& phase) override;
  std::optional<QuestionnaireAnswers> questionnaire(
      const std::string& phase, const std::optional<QuestionnaireAnswers>& prefill) override;
  bool rest(double min_seconds) override;

 private:
  using Clock = std::chrono::steady_clock;
  // Waits for the person (or auto_seconds, unless the gate is held); false if aborted.
  bool wait_gate(std::unique_lock<std::mutex>& lock, double auto_seconds);
  void set_stage_locked(const SessionProgress& progress);

  const double auto_seconds_;
  const std::string held_gate_;
  mutable std::mutex mutex_;
  std::condition_variable changed_;
  LiveView view_;
  Clock::time_point stage_start_ = Clock::now();
  Clock::time_point rest_ends_ = Clock::now();  // the earliest a rest may end
  std::vector<BlockRecord> blocks_;
  bool gate_open_ = false, aborted_ = false;
  QuestionnaireAnswers answers_;
};

}  // namespace mimi
