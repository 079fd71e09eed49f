#include "engine/session_notes.h"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <optional>
#include <stdexcept>

#include "engine/utf8.h"

namespace mimi {

namespace {
// A character that shows nothing where a note is listed: spaces of every width, zero-width ones,
// direction marks and isolates, the byte order mark.
bool shows_nothing(char32_t c) {
  return c == ' ' || c == '\t' || c == '\n' || c == 0xa0 || c == 0x61c || c == 0x180e ||
         (c >= 0x2000 && c <= 0x200f) || c == 0x2028 || c == 0x2029 || c == 0x202f ||
         (c >= 0x205f && c <= 0x2064) || (c >= 0x2066 && c <= 0x2069) || c == 0x3000 || c == 0xfeff;
}
}  // namespace

std::string checked_note_text(const std::string& text) {
  const char* space = " \t\r\n\f\v";
  const std::size_t first = text.find_first_not_of(space);
  if (first == std::string::npos) throw std::invalid_argument("the note is empty");
  std::string trimmed = text.substr(first, text.find_last_not_of(space) - first + 1);
  // Lines and tabs are kept; a pasted CRLF becomes a newline.
  for (std::size_t at; (at = trimmed.find("\r\n")) != std::string::npos;) trimmed.erase(at, 1);
  const std::optional<std::u32string> chars = decode_utf8(trimmed);
  if (!chars) throw std::invalid_argument("the note is not UTF-8 text");
  for (const char32_t c : *chars) {
    // Any other control character (an escape sequence, say) would act on the terminal that
    // lists the notes; a direction override would turn the listing's text around it.
    if ((c < 0x20 && c != '\n' && c != '\t') || (c >= 0x7f && c < 0xa0))
      throw std::invalid_argument("the note holds a control character (only lines and tabs may)");
    if (c >= 0x202a && c <= 0x202e)
      throw std::invalid_argument(
          "the note holds a direction override (U+202A to U+202E), which would reorder the text "
          "around it where notes are listed");
  }
  if (std::all_of(chars->begin(), chars->end(), shows_nothing))
    throw std::invalid_argument("the note is empty (its characters show nothing)");
  return trimmed;
}

nlohmann::json note_where(const SessionProgress& p, bool paused) {
  nlohmann::json where = {
      {"stage", stage_name(p.stage)}, {"block", p.block + 1}, {"episodes_done", p.episodes_done}};
  if (paused) where["paused"] = true;
  return where;
}

nlohmann::json note_where_after(const Recorder& recorder) {
  // A session killed and not resumed yet is still "running" in its recording: not over. Nobody
  // runs it (a note is refused while a session holds the recording), so it is "interrupted", as
  // mimi sessions says.
  const bool interrupted = recorder.session().status == "running";
  return {{"stage", interrupted ? "interrupted" : "after"},
          {"status", interrupted ? "interrupted" : recorder.session().status},
          {"episodes_done", recorder.episode_count()}};
}

std::string note_detail(const SessionNote& note) {
  return nlohmann::json({{"text", note.text}, {"where", note.where}}).dump();
}

std::optional<SessionNote> note_of(const EventRecord& event) {
  if (event.kind != kNoteEvent) return std::nullopt;
  const nlohmann::json detail = nlohmann::json::parse(event.detail, nullptr, false);
  if (!detail.is_object() || !detail.contains("text") || !detail["text"].is_string())
    return std::nullopt;
  SessionNote note{event.time, detail["text"].get<std::string>(), nlohmann::json::object()};
  if (detail.contains("where") && detail["where"].is_object()) note.where = detail["where"];
  return note;
}

std::vector<SessionNote> notes_of(const Recorder& recorder) {
  std::vector<SessionNote> notes;
  for (const EventRecord& e : recorder.event_records())
    if (std::optional<SessionNote> note = note_of(e)) notes.push_back(std::move(*note));
  return notes;
}

namespace {
nlohmann::json note_json(const SessionNote& note) {
  return {{"time", note.time}, {"text", note.text}, {"where", note.where}};
}

// Appends the notes to the first of unsaved_notes_paths that takes them; returns that path, or ""
// when none could be written.
std::string keep_unsaved_notes(const std::string& recording,
                               const std::vector<SessionNote>& notes) {
  std::string lines;
  for (const SessionNote& n : notes) lines += note_json(n).dump() + "\n";
  for (const std::string& path : unsaved_notes_paths(recording)) {
    std::ofstream out(path, std::ios::app | std::ios::binary);
    if (out.write(lines.data(), static_cast<std::streamsize>(lines.size())).flush()) return path;
  }
  return "";
}
}  // namespace

std::vector<std::string> unsaved_notes_paths(const std::string& recording) {
  const std::string name = std::filesystem::path(recording).filename().string();
  return {recording + "-unsaved-notes",
          (std::filesystem::temp_directory_path() / ("mimi-unsaved-notes-" + name)).string()};
}

int recover_unsaved_notes(Recorder& recorder) {
  int recovered = 0;
  for (const std::string& path : unsaved_notes_paths(recorder.path())) {
    std::ifstream in(path, std::ios::binary);
    if (!in) continue;
    std::vector<SessionNote> notes;
    bool readable = true;
    for (std::string line; std::getline(in, line);) {
      const nlohmann::json j = nlohmann::json::parse(line, nullptr, false);
      readable = j.is_object() && j.contains("text") && j["text"].is_string() &&
                 j.contains("time") && j["time"].is_string() &&
                 (!j.contains("where") || j["where"].is_object());
      if (!readable) break;
      notes.push_back({j["time"].get<std::string>(), j["text"].get<std::string>(),
                       j.value("where", nlohmann::json::object())});
    }
    if (!readable) {
      spdlog::warn("{} does not hold notes as mimi keeps them: left as it is", path);
      continue;
    }
    for (const SessionNote& note : notes)
      recorder.add_event(kNoteEvent, note_detail(note), note.time);
    in.close();
    std::filesystem::remove(path);
    spdlog::info("{} note(s) that an earlier run could not record are in the recording now",
                 notes.size());
    recovered += static_cast<int>(notes.size());
  }
  return recovered;
}

NoteWriter::NoteWriter(std::string recording, std::vector<SessionNote> earlier)
    : recording_(std::move(recording)) {
  for (SessionNote& note : earlier) entries_.push_back({std::move(note), State::kWritten, ""});
  thread_ = std::thread([this] { write_queued(); });
}

NoteWriter::~NoteWriter() {
  {
    std::lock_guard lock(mutex_);
    stop_ = true;
  }
  wake_.notify_one();
  thread_.join();
  std::vector<SessionNote> unwritten;
  for (const Entry& e : entries_)
    if (e.state != State::kWritten) unwritten.push_back(e.note);
  if (unwritten.empty()) return;
  try {  // the disk may have room again
    Recorder recorder = Recorder::open(recording_);
    while (!unwritten.empty()) {
      recorder.add_event(kNoteEvent, note_detail(unwritten.front()), unwritten.front().time);
      unwritten.erase(unwritten.begin());
    }
    return;
  } catch (const std::exception&) {
  }
  const std::string kept = keep_unsaved_notes(recording_, unwritten);
  for (const SessionNote& n : unwritten)
    spdlog::error("the note \"{}\" ({}) is not in the recording: {}", n.text, n.time,
                  kept.empty() ? std::string("it could not be kept anywhere either")
                               : "kept in " + kept + ", which resuming or mimi note moves in");
}

void NoteWriter::add(SessionNote note) {
  note.text = checked_note_text(note.text);
  {
    std::lock_guard lock(mutex_);
    // The notes that could not be written (a full disk, say) are tried again first, in order.
    for (std::size_t i = 0; i < entries_.size(); ++i)
      if (entries_[i].state == State::kFailed) {
        entries_[i].state = State::kPending;
        queue_.push_back(i);
      }
    entries_.push_back({std::move(note), State::kPending, ""});
    queue_.push_back(entries_.size() - 1);
  }
  wake_.notify_one();
}

std::vector<NoteWriter::Entry> NoteWriter::entries() const {
  std::lock_guard lock(mutex_);
  return entries_;
}

void NoteWriter::flush() {
  std::unique_lock lock(mutex_);
  idle_.wait(lock, [this] { return queue_.empty() && !writing_; });
}

void NoteWriter::write_queued() {
  // The connection opens with the first note: a session without notes never opens a second one.
  std::optional<Recorder> recorder;
  std::unique_lock lock(mutex_);
  while (true) {
    wake_.wait(lock, [this] { return stop_ || !queue_.empty(); });
    if (queue_.empty()) return;  // stopping, and everything queued is written
    const std::size_t i = queue_.front();
    queue_.pop_front();
    const SessionNote note = entries_[i].note;
    writing_ = true;
    lock.unlock();
    std::string error;
    try {
      if (!recorder) recorder.emplace(Recorder::open(recording_));
      recorder->add_event(kNoteEvent, note_detail(note), note.time);
      spdlog::info("note: {}", note.text);
    } catch (const std::exception& e) {
      error = e.what();
      spdlog::error("the note \"{}\" was not recorded: {}", note.text, error);
    }
    lock.lock();
    entries_[i].state = error.empty() ? State::kWritten : State::kFailed;
    entries_[i].error = error;
    writing_ = false;
    if (queue_.empty()) idle_.notify_all();
  }
}

}  // namespace mimi
