// CSV cells as pandas and R read them back: quoting, exact numbers, and a hand-made recording's
// awkward values (free text with commas, quotes and line breaks; a null; nested config).
#include "engine/recording_export.h"

#include <gtest/gtest.h>

#include <cmath>
#include <cstdlib>
#include <limits>

#include "engine/session_notes.h"
#include "support/csv_table.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

TEST(RecordingExport, CellsAreQuotedOnlyWhenNeeded) {
  EXPECT_EQ(csv_line({"a", "b,c", "say \"hi\"", "two\nlines", ""}),
            "a,\"b,c\",\"say \"\"hi\"\"\",\"two\nlines\",\n");
  EXPECT_EQ(csv_line({"plain"}), "plain\n");
}

TEST(RecordingExport, NumbersReadBackExactly) {
  for (const double v : {0.1, 1.0 / 3.0, -0.0769, 1e-300, 123456789.125, 5e-324, -0.0,
                         std::numeric_limits<double>::max()})
    // strtod, as pandas and R parse (std::stod refuses subnormals such as 5e-324).
    EXPECT_EQ(std::strtod(csv_number(v).c_str(), nullptr), v) << csv_number(v);
  EXPECT_EQ(csv_number(0.5), "0.5");
  EXPECT_EQ(csv_number(2.0), "2");
  EXPECT_EQ(csv_number(std::nan("")), "");
}

TEST(RecordingExport, AwkwardValuesSurviveTheTables) {
  const auto dir = testing::scratch_dir("recording_export_awkward");
  SessionRecord s;
  s.task = "cursor";
  s.config = {{"task", "cursor"}, {"practice_params", {0.25}}, {"nested", {{"on", true}}}};
  s.seed = 18446744073709551615ull;  // the largest seed: unsigned in the table
  s.phase_order = "BA";
  s.source = {{"kind", "mouse"}, {"note", nullptr}};
  s.app_version = "test";
  Recorder r = Recorder::create((dir / "r.sqlite").string(), s);
  const std::string text = "left, then \"up\"\nand down";
  r.add_questionnaire({"B", {1, 7, 4, 2}, text, {}});  // no questions given: the English ones
  r.add_event("pause", "");
  r.add_event("stream_ignored", R"({"problem":"'left, right' is not 2 numbers"})");
  const SessionNote during{
      "2026-12-16T08:20:15.193Z",
      "asked, \"faster?\"",
      {{"stage", "episode"}, {"block", 4}, {"episodes_done", 31}, {"paused", true}}},
      after{"2026-12-16T09:00:00.000Z", "debrief", {{"stage", "after"}}};
  for (const SessionNote& n : {during, after}) r.add_event(kNoteEvent, note_detail(n), n.time);

  const std::vector<CsvTable> tables = export_tables(r);
  ASSERT_EQ(tables.size(), 7u);
  EXPECT_EQ(tables[0].file, "session.csv");
  const testing::CsvTable session = testing::parse_csv(tables[0].text);
  ASSERT_EQ(session.rows.size(), 1u);
  EXPECT_EQ(session.at(0, "seed"), "18446744073709551615");
  EXPECT_EQ(session.at(0, "config_practice_params_0"), "0.25");
  EXPECT_EQ(session.at(0, "config_nested_on"), "1");
  EXPECT_EQ(session.at(0, "source_note"), "");
  EXPECT_EQ(session.at(0, "ended_at"), "");  // still running

  // No block yet: the tables are headers only.
  EXPECT_EQ(tables[1].rows, 0);
  EXPECT_EQ(testing::parse_csv(tables[3].text).header[0], "episode_id");

  const testing::CsvTable answers = testing::parse_csv(tables[4].text);
  ASSERT_EQ(answers.rows.size(), 5u);
  EXPECT_EQ(answers.at(1, "likert"), "7");
  EXPECT_EQ(answers.at(1, "question"),
            "The system responded to my input in the way that I expected");
  EXPECT_EQ(answers.at(4, "text"), text);
  EXPECT_EQ(answers.at(4, "item"), "4");

  EXPECT_EQ(tables[5].file, "events.csv");
  const testing::CsvTable events = testing::parse_csv(tables[5].text);
  ASSERT_EQ(events.rows.size(), 4u);
  EXPECT_EQ(events.header, (std::vector<std::string>{"time", "kind", "detail"}));
  EXPECT_EQ(events.at(0, "kind"), "pause");
  EXPECT_EQ(events.at(0, "detail"), "");
  EXPECT_EQ(events.at(1, "detail"), R"({"problem":"'left, right' is not 2 numbers"})");
  EXPECT_EQ(events.at(1, "time"), r.event_records()[1].time);
  EXPECT_EQ(events.at(1, "time").back(), 'Z');

  EXPECT_EQ(tables[6].file, "notes.csv");
  const testing::CsvTable notes = testing::parse_csv(tables[6].text);
  EXPECT_EQ(notes.header, (std::vector<std::string>{"time", "text", "stage", "block",
                                                    "episodes_done", "paused"}));
  ASSERT_EQ(notes.rows.size(), 2u);
  EXPECT_EQ(notes.at(0, "time"), "2026-12-16T08:20:15.193Z");
  EXPECT_EQ(notes.at(0, "text"), "asked, \"faster?\"");
  EXPECT_EQ(notes.at(0, "stage"), "episode");
  EXPECT_EQ(notes.at(0, "block"), "4");
  EXPECT_EQ(notes.at(0, "episodes_done"), "31");
  EXPECT_EQ(notes.at(0, "paused"), "1");
  EXPECT_EQ(notes.at(1, "stage"), "after");
  EXPECT_EQ(notes.at(1, "block"), "");
  EXPECT_EQ(notes.at(1, "paused"), "0");
}

// A webcam's reading (here two fields of it) becomes columns of steps.csv; a step without one
// (the hand was lost, or the episode's final row) leaves them empty.
TEST(RecordingExport, DeviceReadingsBecomeStepColumns) {
  const auto dir = testing::scratch_dir("recording_export_device");
  SessionRecord s;
  s.task = "lander";
  s.app_version = "test";
  s.phase_order = "AB";
  Recorder r = Recorder::create((dir / "r.sqlite").string(), s);
  BlockRecord block;
  block.phase = "practice";
  block.params = Eigen::VectorXd::Zero(8);
  block.acquisition = "fixed";
  EpisodeRecord e;
  e.block_id = r.add_block(block);
  e.goal = Eigen::VectorXd::Zero(3);
  e.final_state = Eigen::VectorXd::Zero(8);
  e.length = 2;
  for (int t = 0; t < 2; ++t) {
    StepRecord step;
    step.t = t;
    step.state = Eigen::VectorXd::Zero(8);
    step.command = Eigen::VectorXd::Zero(4);
    step.action = Eigen::VectorXd::Zero(2);
    if (t == 0) step.device = {{"frame", 17}, {"distances", {0.5, 0.25}}};
    e.steps.push_back(step);
  }
  r.add_episode(e);

  const testing::CsvTable steps = testing::parse_csv(export_tables(r)[3].text);
  ASSERT_EQ(steps.rows.size(), 3u);  // two steps and the final row
  EXPECT_EQ(steps.header.back(), "device_frame");
  EXPECT_EQ(steps.at(0, "device_distances_0"), "0.5");
  EXPECT_EQ(steps.at(0, "device_distances_1"), "0.25");
  EXPECT_EQ(steps.at(0, "device_frame"), "17");
  EXPECT_EQ(steps.at(1, "device_distances_0"), "");
  EXPECT_EQ(steps.at(2, "device_frame"), "");
}

}  // namespace
}  // namespace mimi
