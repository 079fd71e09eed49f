// One participant's study, start to end: practice, phases A and B in the counterbalanced order,
// questionnaires, recorded episode by episode.
//
// Flow. A block is one interface for episodes_per_block episodes. When its last episode is
// committed, a worker thread scores the block (TUBA estimate averaged over seeds) and, inside
// phase B, tells the optimizer and asks it for the next interface, while the runner shows the
// between-block pause; the runner then waits for whatever is left of the fit and records that
// wait. Everything is a function of the config, the seed and the commands: episode seeds,
// random interfaces, estimator seeds and the optimizer's state all derive from the session seed
// and the block, and the command source's state is saved with every episode, so resume()
// continues a killed session exactly where its last committed episode left it.
#pragma once

#include <atomic>
#include <functional>
#include <memory>
#include <mutex>
#include <optional>
#include <string>
#include <vector>

#include "engine/command_source.h"
#include "engine/interface.h"
#include "engine/questionnaire.h"
#include "engine/recorder.h"
#include "engine/recording_lock.h"
#include "engine/study_config.h"
#include "engine/task.h"

namespace mimi {

struct SessionSetup {
  StudyConfig config;
  std::uint64_t seed = 0;
  int participant = 0;
  std::string phase_order;  // "AB" or "BA"; empty: from config.order and the participant
  nlohmann::json source;    // a description of the command source, stored in the recording
  // Show the between-block screen to simulated users too (they never wait otherwise), to measure
  // what a participant would wait beyond it. Steps still run as fast as possible.
  bool between_block_pauses = false;
  // Run a simulated source at the step period with the between-block screen, as a person would
  // see it (the app's --drive sim). Sources with a person are always paced.
  bool paced = false;
};

// Who paused a session: the experimenter (the dashboard), or the app when the camera failed.
// kWindowClose and kAbortQuestion: while the question whether to stop shows (the pointer is on it,
// not on the task).
enum class PausedBy { kExperimenter, kCamera, kWindowClose, kAbortQuestion, kDisplay };

// The person's side of a session: the app shows the phase instructions and the questionnaire and
// returns when the participant is done. Both are called on the runner's thread and block it; they
// return early (nullopt / false) once the session is aborted, which the app signals itself.
class ParticipantGate {
 public:
  virtual ~ParticipantGate() = default;
  // Before the first episode of a phase (practice, A, B) runs, and again after a resume. Returns
  // false when the session is aborted instead.
  virtual bool instructions(const std::string& phase) = 0;
  // prefill: what a simulated source answered (the app shows it before recording it); nullopt
  // for a person.
  virtual std::optional<QuestionnaireAnswers> questionnaire(
      const std::string& phase, const std::optional<QuestionnaireAnswers>& prefill) = 0;
  // A rest between blocks (config.rest_every_blocks), which the participant ends, but not before
  // min_seconds (config.rest_min_seconds). Returns false when the session is aborted instead. A
  // gate without a rest screen passes at once.
  virtual bool rest(double /*min_seconds*/) { return true; }
};

// One block of the protocol, before it runs.
struct PlannedBlock {
  std::string phase;  // practice | A | B
  int phase_index = 0;
  int episodes = 0;
};
std::vector<PlannedBlock> plan_blocks(const StudyConfig& config, const std::string& phase_order);
// Whether the participant rests after block k of the plan (config.rest_every_blocks).
bool rest_after(const StudyConfig& config, const std::vector<PlannedBlock>& plan, std::size_t k);

// Where a session is, for whoever shows it.
enum class SessionStage {
  kInstructions,
  kEpisode,
  kBetweenBlocks,
  kRest,
  kQuestionnaire,
  kFinished,
  kAborted
};
const char* stage_name(SessionStage stage);

struct SessionProgress {
  int episodes_done = 0, episodes_total = 0;
  int block = 0, blocks_total = 0;  // block being run (0-based)
  std::string phase;
  int phase_block = 0, phase_blocks = 0;  // the block's place in its phase (0-based) and the count
  SessionStage stage = SessionStage::kEpisode;
  bool next_ready = true;  // between blocks: the next interface is ready (the fit has finished)
};

class StudySession {
 public:
  // A new recording at path (which must not exist).
  static std::unique_ptr<StudySession> create(const std::string& path, SessionSetup setup,
                                              CommandSource& source);
  // The same, with the lock on path already held (taken before an old recording was removed).
  static std::unique_ptr<StudySession> create(RecordingLock lock, const std::string& path,
                                              SessionSetup setup, CommandSource& source);
  // Continues the recording at path. Throws std::invalid_argument if it cannot be resumed.
  static std::unique_ptr<StudySession> resume(const std::string& path, CommandSource& source);

  // Runs to the end of the protocol; returns false when aborted (every committed episode stays).
  // An error that stops it is recorded as an `error` event where the recording can take one, and
  // rethrown; the recording stays resumable.
  bool run();
  void request_abort() { abort_ = true; }
  // Empty while the session's lock still guards its recording where it was; else why not (the
  // file moved away, or taken by another session). Not while the runner runs.
  std::string recording_lost() { return lock_.check(); }
  // Paces a simulated source like a person (see SessionSetup::paced); set before run().
  void set_paced(bool paced) { setup_.paced = paced; }
  // Shows simulated users the between-block screen (SessionSetup::between_block_pauses); set
  // before run(). Not recorded: a resume sets it again, as it changes no score.
  void set_between_block_pauses(bool pauses) { setup_.between_block_pauses = pauses; }
  // Holds the runner before its next step (recorded as a pause or resume event, "by" whom).
  void set_paused(bool paused, PausedBy by = PausedBy::kExperimenter);
  bool paused() const { return paused_; }
  PausedBy paused_by() const { return paused_by_; }  // who paused it last
  // An event from another thread (the app's frame times, say), stamped with the time of the call:
  // recorded by the runner with the next episode, or when the session ends. Thread-safe.
  void post_event(const std::string& kind, const std::string& detail);

  const Recorder& recorder() const { return recorder_; }
  const SessionSetup& setup() const { return setup_; }
  // The person's screens; without one (simulated users) they are skipped.
  void set_participant(ParticipantGate* gate) { gate_ = gate; }

  // Called on the runner's thread: after every episode and at every change of stage.
  std::function<void(const SessionProgress&)> on_progress;
  // After every step, with the task in its new state.
  std::function<void(const Task&, const StepRecord&)> on_step;
  // When a block opens (not yet scored) and again when its score is recorded.
  std::function<void(const BlockRecord&)> on_block;

 private:
  StudySession(RecordingLock lock, Recorder recorder, SessionSetup setup, CommandSource& source);
  BlockRecord open_block(std::size_t k, const std::vector<BlockRecord>& done);
  EpisodeRecord run_episode(const BlockRecord& block, int index);
  // The phase's questionnaire, if it has one still unanswered (k: the phase's last block).
  bool finish_phase(std::size_t k, const std::string& phase);
  void report(std::size_t block, SessionStage stage, bool next_ready = true);
  // Scores a finished block on the worker while the between-block screen shows; false if aborted.
  bool score_finished_block(std::size_t k, BlockRecord& block,
                            const std::vector<EpisodeRecord>& episodes);
  bool abort_session(std::size_t block, const std::string& where);
  bool run_protocol();

  RecordingLock lock_;  // first: held until the recorder has closed
  Recorder recorder_;
  SessionSetup setup_;
  CommandSource& source_;
  std::unique_ptr<Task> task_;
  std::unique_ptr<Interface> interface_;
  ParticipantGate* gate_ = nullptr;
  std::vector<PlannedBlock> plan_;
  int episodes_done_ = 0, episodes_total_ = 0;
  void flush_events();  // records the posted events (runner's thread)

  std::atomic<bool> abort_{false}, paused_{false};
  std::atomic<PausedBy> paused_by_{PausedBy::kExperimenter};
  std::mutex events_mutex_;
  std::vector<EventRecord> posted_events_;  // stamped when posted, written at the next write
};

// The estimator kernels (dense_kernels().isa: avx512, avx2 or generic) that scored the recording,
// from its start event; "" for one recorded before they were noted. Scores agree in every bit only
// between runs with the same kernels, so a resume with others is warned of.
std::string recorded_kernels(const Recorder& recorder);

}  // namespace mimi
