#include "engine/session_notes.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <thread>

#include "support/run_mimi.h"
#include "support/small_disk.h"

namespace mimi {
namespace {

std::string new_recording(const std::string& name) {
  const auto dir = testing::scratch_dir(name);
  const std::string path = (dir / "r.sqlite").string();
  SessionRecord s;
  s.task = "cursor";
  s.config = {{"task", "cursor"}};
  s.phase_order = "AB";
  s.source = {{"kind", "sim"}};
  s.app_version = "test";
  Recorder::create(path, s);
  return path;
}

SessionNote note(const std::string& text, int block) {
  return {utc_now(), text, {{"stage", "episode"}, {"block", block}, {"episodes_done", 3 * block}}};
}

TEST(SessionNotes, TextIsTrimmedAndMustBeUtf8WithoutControlCharacters) {
  EXPECT_EQ(checked_note_text("  sneezed in block 7\n"), "sneezed in block 7");
  EXPECT_EQ(checked_note_text("two\nlines"), "two\nlines");
  EXPECT_EQ(checked_note_text("נבדק עייף"), "נבדק עייף");
  EXPECT_THROW(checked_note_text(""), std::invalid_argument);
  EXPECT_THROW(checked_note_text(" \t\n "), std::invalid_argument);
  EXPECT_THROW(checked_note_text("caf\xe9"), std::invalid_argument);  // Latin-1, not UTF-8
  EXPECT_EQ(checked_note_text("pasted\r\nfrom\tmail"), "pasted\nfrom\tmail");
  for (const std::string bad : {"clear\x1b[2J", "bell\x07", "back\rwards", "del\x7f"})
    EXPECT_THROW(checked_note_text(bad), std::invalid_argument) << bad;
}

TEST(SessionNotes, DetailRoundTripsAndOtherEventsAreNotNotes) {
  const SessionNote n = note("asked to go faster", 4);
  const std::optional<SessionNote> back = note_of({n.time, kNoteEvent, note_detail(n)});
  ASSERT_TRUE(back);
  EXPECT_EQ(back->time, n.time);
  EXPECT_EQ(back->text, n.text);
  EXPECT_EQ(back->where, n.where);
  EXPECT_FALSE(note_of({n.time, "pause", "by the experimenter"}));
  EXPECT_FALSE(note_of({n.time, kNoteEvent, "not json"}));
  EXPECT_FALSE(note_of({n.time, kNoteEvent, R"({"text": 3})"}));
  const std::optional<SessionNote> bare = note_of({n.time, kNoteEvent, R"({"text": "x"})"});
  ASSERT_TRUE(bare);
  EXPECT_TRUE(bare->where.is_object());
}

TEST(NoteWriter, WritesEachNoteAndListsTheEarlierOnesFirst) {
  const std::string path = new_recording("notes_write");
  {
    Recorder r = Recorder::open(path);
    r.add_event(kNoteEvent, note_detail(note("from the first run", 1)));
    r.add_event("pause", "by the experimenter");
  }
  NoteWriter writer(path, notes_of(Recorder::open(path)));
  writer.add(note("  participant sneezed  ", 2));
  writer.add(note("fire alarm", 3));
  EXPECT_THROW(writer.add(note("   ", 3)), std::invalid_argument);
  writer.flush();
  const std::vector<NoteWriter::Entry> entries = writer.entries();
  ASSERT_EQ(entries.size(), 3u);
  EXPECT_EQ(entries[0].note.text, "from the first run");
  EXPECT_EQ(entries[1].note.text, "participant sneezed");
  for (const NoteWriter::Entry& e : entries) EXPECT_EQ(e.state, NoteWriter::State::kWritten);

  const std::vector<SessionNote> recorded = notes_of(Recorder::open(path));
  ASSERT_EQ(recorded.size(), 3u);
  EXPECT_EQ(recorded[1].text, "participant sneezed");
  EXPECT_EQ(recorded[1].time, entries[1].note.time);
  EXPECT_EQ(recorded[2].where["block"], 3);
}

TEST(NoteWriter, ANoteThatCannotBeWrittenIsKeptAndSaysWhy) {
  const auto dir = testing::scratch_dir("notes_missing");
  NoteWriter writer((dir / "gone.sqlite").string(), {});
  writer.add(note("kept on the dashboard", 1));
  writer.flush();
  const std::vector<NoteWriter::Entry> entries = writer.entries();
  ASSERT_EQ(entries.size(), 1u);
  EXPECT_EQ(entries[0].state, NoteWriter::State::kFailed);
  EXPECT_NE(entries[0].error.find("does not exist"), std::string::npos) << entries[0].error;
  EXPECT_EQ(entries[0].note.text, "kept on the dashboard");
}

// A note the writer could not record by the time it stopped is kept beside the recording, and
// moved into it, as and where it was written, when the session resumes (recover_unsaved_notes).
TEST(NoteWriter, ANoteNeverRecordedIsKeptBesideTheRecordingAndMovedInLater) {
  const auto dir = testing::scratch_dir("notes_unsaved");
  const std::string path = (dir / "late.sqlite").string();
  const SessionNote lost = note("written before the recording could take it", 2);
  { NoteWriter(path, {}).add(lost); }
  const std::string kept = unsaved_notes_paths(path)[0];
  ASSERT_TRUE(std::filesystem::exists(kept));
  SessionRecord s;
  s.task = "cursor";
  s.config = {{"task", "cursor"}};
  s.phase_order = "AB";
  s.source = {{"kind", "sim"}};
  Recorder r = Recorder::create(path, s);
  EXPECT_EQ(recover_unsaved_notes(r), 1);
  EXPECT_FALSE(std::filesystem::exists(kept));
  const std::vector<SessionNote> recorded = notes_of(r);
  ASSERT_EQ(recorded.size(), 1u);
  EXPECT_EQ(recorded[0].text, lost.text);
  EXPECT_EQ(recorded[0].time, lost.time);
  EXPECT_EQ(recorded[0].where, lost.where);
  EXPECT_EQ(recover_unsaved_notes(r), 0);
  // A file there that is not notes as mimi keeps them is left alone.
  std::ofstream(kept) << "not json\n";
  EXPECT_EQ(recover_unsaved_notes(r), 0);
  EXPECT_TRUE(std::filesystem::exists(kept));
  EXPECT_EQ(notes_of(r).size(), 1u);
}

// A full disk: the note stays listed, failed with why, and is written with the next note once
// there is room again, or when the writer stops.
TEST(NoteWriter, ANoteThatFoundTheDiskFullIsWrittenWithTheNextOne) {
  const auto dir = testing::small_disk_scratch_dir("notes_full_disk");
  const testing::SmallDisk disk(dir / "small", "400k");
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (needs root)";
  const std::string path = (disk.dir / "r.sqlite").string();
  {
    SessionRecord s;
    s.task = "cursor";
    s.config = {{"task", "cursor"}};
    s.phase_order = "AB";
    s.source = {{"kind", "sim"}};
    Recorder::create(path, s);
  }
  NoteWriter writer(path, {});
  writer.add(note("written while there is room", 1));
  writer.flush();
  const auto filler = disk.dir / "filler";
  const auto fill = [&] {
    std::ofstream out(filler, std::ios::binary);
    const std::string block(4096, 'x');
    for (int i = 0; i < 200 && out; ++i) out.write(block.data(), block.size()), out.flush();
  };
  fill();
  writer.add(note("the disk is full " + std::string(3000, '.'), 2));
  writer.flush();
  std::vector<NoteWriter::Entry> entries = writer.entries();
  ASSERT_EQ(entries.size(), 2u);
  EXPECT_EQ(entries[0].state, NoteWriter::State::kWritten);
  EXPECT_EQ(entries[1].state, NoteWriter::State::kFailed);
  EXPECT_FALSE(entries[1].error.empty());

  std::filesystem::remove(filler);
  writer.add(note("room again", 3));
  writer.flush();
  entries = writer.entries();
  for (const NoteWriter::Entry& e : entries) EXPECT_EQ(e.state, NoteWriter::State::kWritten);
  const std::vector<SessionNote> recorded = notes_of(Recorder::open(path));
  ASSERT_EQ(recorded.size(), 3u);
  EXPECT_EQ(recorded[1].where["block"], 2);  // in the order written
  EXPECT_EQ(recorded[2].text, "room again");

  {
    NoteWriter last(path, recorded);
    fill();
    last.add(note("full again " + std::string(3000, '.'), 4));
    last.flush();
    EXPECT_EQ(last.entries().back().state, NoteWriter::State::kFailed);
    std::filesystem::remove(filler);
  }  // stopping, it tries once more
  EXPECT_EQ(notes_of(Recorder::open(path)).size(), 4u);
  for (const std::string& kept : unsaved_notes_paths(path))
    EXPECT_FALSE(std::filesystem::exists(kept)) << kept;
}

// The runner commits episodes on its own connection while the notes are written: both get in.
TEST(NoteWriter, WritesBesideARunnerCommittingEpisodes) {
  const std::string path = new_recording("notes_beside_runner");
  constexpr int kEpisodes = 40, kNotes = 25;
  std::thread runner([&] {
    Recorder r = Recorder::open(path);
    BlockRecord b;
    b.phase = "A";
    b.params = Eigen::VectorXd::Zero(1);
    b.acquisition = "random";
    const int id = r.add_block(b);
    for (int i = 0; i < kEpisodes; ++i) {
      EpisodeRecord e;
      e.block_id = id;
      e.index = i;
      e.goal = e.final_state = Eigen::Vector2d(0.5, 0.5);
      e.started_at = e.ended_at = utc_now();
      for (int t = 0; t < 50; ++t) e.steps.push_back({t, 0.0, e.goal, e.goal, e.goal, {}});
      r.add_episode(e);
    }
  });
  {
    NoteWriter writer(path, {});
    for (int i = 0; i < kNotes; ++i) writer.add(note("note " + std::to_string(i), 1));
    // Destroyed here: what is still queued is written first.
  }
  runner.join();
  const Recorder r = Recorder::open(path);
  EXPECT_EQ(r.episode_count(), kEpisodes);
  const std::vector<SessionNote> notes = notes_of(r);
  ASSERT_EQ(notes.size(), static_cast<std::size_t>(kNotes));
  EXPECT_EQ(notes.back().text, "note 24");
}

}  // namespace
}  // namespace mimi
