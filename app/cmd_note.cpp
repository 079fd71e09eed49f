// mimi note: the experimenter's notes on a recording after its session (the dashboard takes them
// during one): adds one, or lists them.
#include <iostream>
#include <memory>
#include <optional>

#include "app/cli_util.h"
#include "app/commands.h"
#include "engine/recording_lock.h"
#include "engine/session_notes.h"

namespace mimi {

namespace {
struct NoteOptions {
  std::string recording;
  std::string text;
  const CLI::Option* text_option = nullptr;  // given (if empty, an error) or not (a listing)
  bool json = false;
};

nlohmann::json note_json(const SessionNote& n) {
  return {{"time", n.time}, {"text", n.text}, {"where", n.where}};
}

// "block 4, after 31 episodes" or "after the session"; for the plain listing.
std::string where_text(const nlohmann::json& where) {
  if (where.value("stage", "") == "after") return "after the session";
  if (where.value("stage", "") == "interrupted")
    return "while the session was interrupted" +
           (where.contains("episodes_done") && where["episodes_done"].is_number()
                ? ", " + where["episodes_done"].dump() + " episodes recorded"
                : std::string());
  std::string out = where.value("stage", "");
  if (where.contains("block") && where["block"].is_number())
    out += (out.empty() ? "" : ", ") + std::string("block ") + where["block"].dump();
  if (where.contains("episodes_done") && where["episodes_done"].is_number())
    out += (out.empty() ? "" : ", ") + where["episodes_done"].dump() + " episodes recorded";
  return out;
}

int run_note(const NoteOptions& o) {
  const bool adding = o.text_option->count() > 0;
  const std::string text = adding ? checked_note_text(o.text) : "";
  // Opened first: a recording that is not there gets no lock file beside it. Only listed, it is
  // read as it is (on read-only storage too).
  Recorder recorder = adding ? Recorder::open(o.recording) : Recorder::open_to_read(o.recording);
  std::optional<RecordingLock> lock;
  try {
    lock.emplace(o.recording);
  } catch (const std::invalid_argument&) {
    if (adding)
      throw UsageError("recording " + o.recording +
                       " is in use by a running session: write the note on its dashboard");
  }
  // Notes a session could not record before it ended (a full disk) go in first, where they were.
  const int recovered = lock ? recover_unsaved_notes(recorder) : 0;
  std::optional<SessionNote> added;
  if (adding) {
    added = SessionNote{utc_now(), text, note_where_after(recorder)};
    recorder.add_event(kNoteEvent, note_detail(*added), added->time);
  }
  (void)recorder.session();  // a damaged session row is refused when listing too, not only adding
  const std::vector<SessionNote> notes = notes_of(recorder);
  if (o.json) {
    nlohmann::json all = nlohmann::json::array();
    for (const SessionNote& n : notes) all.push_back(note_json(n));
    print_report({{"recording", o.recording},
                  {"added", added ? note_json(*added) : nlohmann::json()},
                  {"recovered", recovered},
                  {"notes", all}},
                 true);
    return 0;
  }
  if (recovered > 0)
    std::cout << recovered << " note(s) that the session could not record are in it now\n";
  if (notes.empty()) std::cout << o.recording << ": no notes\n";
  // A note of several lines goes on under its first, indented, so that each note starts a line.
  for (const SessionNote& n : notes) {
    std::string text = n.text;
    for (std::size_t at = 0; (at = text.find('\n', at)) != std::string::npos; at += 5)
      text.replace(at, 1, "\n    ");
    std::cout << n.time << "  (" << where_text(n.where) << ")  " << text << "\n";
  }
  return 0;
}
}  // namespace

Subcommand add_note_command(CLI::App& app) {
  auto o = std::make_shared<NoteOptions>();
  CLI::App* sub = app.add_subcommand(
      "note",
      "The experimenter's notes on a recording: add one after the session (during one, the "
      "dashboard takes them), or list them all");
  sub->add_option("recording", o->recording, "Recording (.sqlite)")->required();
  o->text_option = sub->add_option("text", o->text,
                                   "The note to add (quoted); without it, the notes are listed");
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {sub, [o] { return run_note(*o); }};
}

}  // namespace mimi
