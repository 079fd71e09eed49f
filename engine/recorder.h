// One SQLite file per session (WAL mode). A finished episode, with all its steps, is committed in
// one transaction before the next begins, so a killed session loses at most the episode in
// progress. The schema (version 2):
//
//   session(id=1, task, config JSON, seed, participant, phase_order, source JSON, app_version,
//           started_at, ended_at, status)             status: running | finished | aborted
//   blocks(id, phase, phase_index, params JSON, acquisition, predicted_mean, predicted_std,
//          optimizer_state JSON, proposal_seconds, mi, mi_std, true_reward, wait_seconds,
//          scored_at)                                  phase: practice | A | B
//   episodes(id, block_id, idx, seed, goal JSON, success, true_reward, length, final_state JSON,
//            source_state JSON, started_at, ended_at)
//   steps(episode_id, t, wall_time, state JSON, command JSON, action JSON, device JSON)
//         device: what the input device read at the step (webcam: the hand's landmarks), or NULL
//   questionnaire(phase, item, question, likert, text)  item 0..3: Likert 1..7; item 4: text
//   events(id, time, kind, detail)
//
// Vectors are JSON arrays of numbers (exact round trip); times are ISO 8601 UTC, wall_time is
// the step's wall-clock time in Unix seconds (what the study session records). A version-1
// recording (no steps.device) is upgraded in place when opened.
#pragma once

#include <sqlite3.h>

#include <Eigen/Core>
#include <functional>
#include <nlohmann/json.hpp>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace mimi {

inline constexpr int kRecordingSchemaVersion = 2;

// Writing the recording failed for a reason outside the program: a full disk, an I/O error, a
// read-only file. What was committed before stays; the session can be resumed once it is fixed.
struct RecordingWriteError : std::runtime_error {
  using std::runtime_error::runtime_error;
};

struct SessionRecord {
  std::string task;
  nlohmann::json config;
  std::uint64_t seed = 0;
  int participant = 0;
  std::string phase_order;  // "AB" or "BA"
  nlohmann::json source;    // what produced the commands, enough to rebuild a simulated user
  std::string app_version;
  std::string started_at, ended_at, status;
};

struct BlockRecord {
  int id = 0;  // assigned by add_block
  std::string phase;
  int phase_index = 0;
  Eigen::VectorXd params;
  std::string acquisition;  // "fixed" (practice), "random" (phase A), "initial", "ei", "pi", "lcb"
  std::optional<double> predicted_mean, predicted_std;
  nlohmann::json optimizer_state;  // phase B: the optimizer after proposing this block
  double proposal_seconds = 0.0;
  std::optional<double> mi, mi_std, true_reward;  // set once scored
  double wait_seconds = 0.0;  // what the participant waited beyond the between-block screen
};

struct StepRecord {
  int t = 0;
  double wall_time = 0.0;
  Eigen::VectorXd state, command, action;
  nlohmann::json device;  // null unless the device reports more than its command
};

struct EpisodeRecord {
  int id = 0;  // the episodes row's id, set when read (add_episode ignores it)
  int block_id = 0;
  int index = 0;
  std::uint64_t seed = 0;
  Eigen::VectorXd goal;
  bool success = false;
  double true_reward = 0.0;
  int length = 0;
  Eigen::VectorXd final_state;
  nlohmann::json source_state;  // the command source after this episode (for resume)
  std::string started_at, ended_at;
  std::vector<StepRecord> steps;  // empty when read without steps
};

struct EventRecord {
  std::string time;  // ISO 8601 UTC, when it happened
  std::string kind, detail;
};

struct QuestionnaireRecord {
  std::string phase;
  std::vector<int> likert;
  std::string text;
  // The four statements and the open question as the participant read them; empty: English.
  std::vector<std::string> questions;
  std::string question(std::size_t item) const;  // items 0..3 the statements, 4 the question
};

// Why no new recording may be made at path: one is there, or the WAL or journal of one deleted
// without them (SQLite would read its pages into the new file); nullopt when one may.
std::optional<std::string> recording_path_in_use(const std::string& path);
// Throws std::invalid_argument, saying why, when recording_path_in_use(path).
void require_new_recording_path(const std::string& path);

class Recorder {
 public:
  // Creates a new recording; throws std::invalid_argument if path exists or cannot be written.
  static Recorder create(const std::string& path, const SessionRecord& session);
  // Opens an existing one; throws std::invalid_argument for a missing, damaged or newer file.
  static Recorder open(const std::string& path);
  // The same, to read: the WAL a killed session left beside its file is left as it was found
  // (closing would otherwise fold it into the file and delete it), so reading a recording never
  // changes its files. A recording on storage that cannot be written (a read-only share, a
  // write-protected folder), where SQLite cannot make the index a WAL file needs, is read as an
  // immutable file, unless a WAL is beside it (then the error says to copy the two).
  static Recorder open_to_read(const std::string& path);
  ~Recorder();
  Recorder(Recorder&& other) noexcept;
  Recorder& operator=(Recorder&&) = delete;
  Recorder(const Recorder&) = delete;

  const std::string& path() const { return path_; }
  // Runs before each write below, and may refuse it by throwing: the session's check that its
  // lock still guards the file. None by default.
  void set_write_guard(std::function<void()> guard) { write_guard_ = std::move(guard); }

  SessionRecord session() const;
  void set_status(const std::string& status);  // also stamps ended_at unless "running"

  int add_block(const BlockRecord& block);
  // mi and mi_std are null for a block that could not be scored (its true reward still counts).
  void set_block_score(int block_id, std::optional<double> mi, std::optional<double> mi_std,
                       double true_reward, double wait_seconds);
  // One transaction: the episode row and all its steps.
  void add_episode(const EpisodeRecord& episode);
  void add_questionnaire(const QuestionnaireRecord& answers);
  // time: when it happened (utc_now() format); now if empty.
  void add_event(const std::string& kind, const std::string& detail, const std::string& time = {});

  // Merges the WAL into the file itself (SQLite does it too when the last connection closes),
  // so that the file alone holds the session. Empty, or why it could not be merged (a full
  // disk): then the file needs its FILE-wal beside it.
  std::string merge_wal();

  std::vector<BlockRecord> blocks() const;
  std::vector<EpisodeRecord> episodes(int block_id, bool with_steps) const;
  // One episode by its id; throws std::invalid_argument when there is none.
  EpisodeRecord episode(int episode_id, bool with_steps) const;
  int episode_count() const;  // committed episodes, all blocks
  std::vector<QuestionnaireRecord> questionnaires() const;
  std::vector<EventRecord> event_records() const;                   // in the order recorded
  std::vector<std::pair<std::string, std::string>> events() const;  // (kind, detail)

 private:
  // How many numbers each stored vector of the session's task holds; one of another size is
  // damage, since every reader indexes them by the task's sizes.
  struct VectorSizes {
    long params = 0, goal = 0, state = 0, command = 0, action = 0;
  };
  static VectorSizes task_vector_sizes(const std::string& task);

  Recorder(sqlite3* db, std::string path) : db_(db), path_(std::move(path)) {}
  // open()'s checks on a connection to `name` (the path, or an SQLite URI of it) with flags.
  static Recorder open_checked(const std::string& path, const std::string& name, int flags);
  // Ends the open transaction, if SQLite has not already (it rolls back itself on a full disk).
  void rollback() noexcept;
  void exec(const char* sql) const;
  // The episodes `where` (an SQL condition on one bound key) picks, in its order.
  std::vector<EpisodeRecord> read_episodes(const char* where, long long key, bool with_steps) const;

  void guard_write() const {
    if (write_guard_) write_guard_();
  }

  sqlite3* db_ = nullptr;
  std::string path_;
  VectorSizes sizes_;
  std::function<void()> write_guard_;
};

// Current UTC time as ISO 8601 with milliseconds.
std::string utc_now();

}  // namespace mimi
