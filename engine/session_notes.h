// The experimenter's notes on a session, what a lab's log book holds ("the participant sneezed",
// "asked whether the dot could go faster", "fire alarm, paused 4 minutes"): free text, stamped
// when written and kept in the recording as `note` events, so that they line up with the
// episodes. The dashboard writes them during a session (NoteWriter) and `mimi note` afterwards.
#pragma once

#include <condition_variable>
#include <deque>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "engine/recorder.h"
#include "engine/study_session.h"

namespace mimi {

inline constexpr const char* kNoteEvent = "note";

struct SessionNote {
  std::string time;  // ISO 8601 UTC (utc_now()), when it was written
  std::string text;
  // Where the session was (note_where): {"stage", "block", "episodes_done", "paused" if so} while
  // it runs (block numbered from 1 as the recording numbers them, episodes_done the episodes
  // recorded before the note), or {"stage": "after", "status", "episodes_done"} for a note added
  // once it had ended, "interrupted" instead of "after" while it was stopped before its end and
  // not resumed yet (note_where_after).
  nlohmann::json where = nlohmann::json::object();
};

// Where the session is, for a note written now: while it runs (paused or not), and once it has
// ended (with the recording's status and its episodes).
nlohmann::json note_where(const SessionProgress& progress, bool paused);
nlohmann::json note_where_after(const Recorder& recorder);

// The text with the white space at its ends removed. Throws std::invalid_argument when nothing is
// left or the text is not UTF-8 (a note must be readable wherever the recording goes).
std::string checked_note_text(const std::string& text);

// The note as its event's detail, and back (nullopt for an event that is not a readable note).
std::string note_detail(const SessionNote& note);
std::optional<SessionNote> note_of(const EventRecord& event);
// The recording's notes, in the order written.
std::vector<SessionNote> notes_of(const Recorder& recorder);

// Notes that could not be written into the recording by the time their writer stopped (a full
// disk, say) are kept in a file of JSON lines ({"time", "text", "where"}): beside the recording
// (FILE.sqlite-unsaved-notes), or where that cannot be written, in the system's temp folder
// (mimi-unsaved-notes-FILE.sqlite). Both places, in that order.
std::vector<std::string> unsaved_notes_paths(const std::string& recording);
// Moves the notes kept by an earlier run into the recording, with the time and place they were
// written, and removes their file; returns how many. Called when a session resumes and by
// `mimi note`. A file that is not readable notes is left where it is, and its lines are skipped.
int recover_unsaved_notes(Recorder& recorder);

// Records notes on a thread of its own, through its own connection to the recording, so that the
// one typing never waits on the disk or on the runner's transaction (SQLite serialises the two
// writers). The notes of earlier runs of the session are listed too.
class NoteWriter {
 public:
  enum class State { kWritten, kPending, kFailed };
  struct Entry {
    SessionNote note;
    State state = State::kPending;
    std::string error;  // why it could not be written (kFailed)
  };

  // earlier: the recording's notes already written (notes_of), listed first.
  NoteWriter(std::string recording, std::vector<SessionNote> earlier);
  // Writes what is still queued, then stops; tries the notes that failed once more, and keeps
  // those that fail again beside the recording (unsaved_notes_paths), so none is lost.
  ~NoteWriter();
  NoteWriter(const NoteWriter&) = delete;
  NoteWriter& operator=(const NoteWriter&) = delete;

  // Queues the note and returns at once; text as checked_note_text wants it. The notes that
  // could not be written are queued again before it.
  void add(SessionNote note);
  // Every note, in the order written, with its state now.
  std::vector<Entry> entries() const;
  // Blocks until every queued note is written or has failed (for tests and the app's exit).
  void flush();

 private:
  void write_queued();

  std::string recording_;
  mutable std::mutex mutex_;
  std::condition_variable wake_, idle_;
  std::vector<Entry> entries_;
  std::deque<std::size_t> queue_;  // indexes into entries_
  bool writing_ = false, stop_ = false;
  std::thread thread_;  // last: it starts once the rest is ready
};

}  // namespace mimi
