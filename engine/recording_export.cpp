#include "engine/recording_export.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <optional>
#include <set>
#include <unordered_map>
#include <utility>

#include "engine/questionnaire.h"
#include "engine/session_notes.h"

namespace mimi {

namespace {
using Row = std::vector<std::string>;

std::string optional_number(const std::optional<double>& v) {
  return v ? csv_number(*v) : "";
}

// name_0 .. name_{width-1}
void append_names(Row& header, const std::string& name, long width) {
  for (long i = 0; i < width; ++i) header.push_back(name + "_" + std::to_string(i));
}
// v's entries, padded with empty cells to width.
void append_vector(Row& row, const Eigen::VectorXd& v, long width) {
  for (long i = 0; i < width; ++i) row.push_back(i < v.size() ? csv_number(v[i]) : "");
}

// A JSON value as named cells: objects and arrays become name_key and name_index columns.
void flatten(const nlohmann::json& v, const std::string& name,
             std::vector<std::pair<std::string, std::string>>& out) {
  if (v.is_object()) {
    for (const auto& [key, item] : v.items()) flatten(item, name + "_" + key, out);
  } else if (v.is_array()) {
    for (std::size_t i = 0; i < v.size(); ++i) flatten(v[i], name + "_" + std::to_string(i), out);
  } else if (v.is_null()) {
    out.emplace_back(name, "");
  } else if (v.is_boolean()) {
    out.emplace_back(name, v.get<bool>() ? "1" : "0");
  } else if (v.is_number_float()) {
    out.emplace_back(name, csv_number(v.get<double>()));
  } else if (v.is_string()) {
    out.emplace_back(name, v.get<std::string>());
  } else {
    out.emplace_back(name, v.dump());  // integers
  }
}

// A table under construction.
struct Table {
  explicit Table(std::string name) : file(std::move(name)) {}
  std::string file;
  std::string text;
  long rows = 0;
  void header(const Row& names) { text += csv_line(names); }
  void add(const Row& cells) {
    text += csv_line(cells);
    ++rows;
  }
  CsvTable done() { return {file, std::move(text), rows}; }
};

struct BlockData {
  BlockRecord block;
  std::vector<EpisodeRecord> episodes;  // with their steps
};

CsvTable session_table(const SessionRecord& s) {
  std::vector<std::pair<std::string, std::string>> cells = {
      {"task", s.task},
      {"seed", std::to_string(s.seed)},
      {"participant", std::to_string(s.participant)},
      {"phase_order", s.phase_order},
      {"status", s.status},
      {"started_at", s.started_at},
      {"ended_at", s.ended_at},
      {"app_version", s.app_version}};
  flatten(s.source, "source", cells);
  flatten(s.config, "config", cells);
  Row names, values;
  for (auto& [name, value] : cells) {
    names.push_back(name);
    values.push_back(value);
  }
  Table t("session.csv");
  t.header(names);
  t.add(values);
  return t.done();
}

CsvTable blocks_table(const std::vector<BlockData>& data) {
  long params = 0;
  for (const BlockData& d : data)
    params = std::max(params, static_cast<long>(d.block.params.size()));
  Row header = {"block_id", "phase", "phase_index", "acquisition"};
  append_names(header, "params", params);
  for (const char* name : {"predicted_mean", "predicted_std", "proposal_seconds", "mi", "mi_std",
                           "true_reward", "wait_seconds", "episodes"})
    header.push_back(name);
  Table t("blocks.csv");
  t.header(header);
  for (const BlockData& d : data) {
    const BlockRecord& b = d.block;
    Row row = {std::to_string(b.id), b.phase, std::to_string(b.phase_index), b.acquisition};
    append_vector(row, b.params, params);
    // A block not yet scored (practice, or an aborted session's last) has empty score cells.
    const bool scored = b.mi.has_value();
    for (const std::string& cell :
         {optional_number(b.predicted_mean), optional_number(b.predicted_std),
          csv_number(b.proposal_seconds), optional_number(b.mi), optional_number(b.mi_std),
          optional_number(b.true_reward), scored ? csv_number(b.wait_seconds) : std::string(),
          std::to_string(d.episodes.size())})
      row.push_back(cell);
    t.add(row);
  }
  return t.done();
}

CsvTable episodes_table(const std::vector<BlockData>& data) {
  long goal = 0, state = 0;
  for (const BlockData& d : data)
    for (const EpisodeRecord& e : d.episodes) {
      goal = std::max(goal, static_cast<long>(e.goal.size()));
      state = std::max(state, static_cast<long>(e.final_state.size()));
    }
  Row header = {"episode_id", "block_id", "phase", "idx", "seed"};
  append_names(header, "goal", goal);
  for (const char* name : {"success", "true_reward", "length"}) header.push_back(name);
  append_names(header, "final_state", state);
  header.push_back("started_at");
  header.push_back("ended_at");
  Table t("episodes.csv");
  t.header(header);
  for (const BlockData& d : data)
    for (const EpisodeRecord& e : d.episodes) {
      Row row = {std::to_string(e.id), std::to_string(e.block_id), d.block.phase,
                 std::to_string(e.index), std::to_string(e.seed)};
      append_vector(row, e.goal, goal);
      row.push_back(e.success ? "1" : "0");
      row.push_back(csv_number(e.true_reward));
      row.push_back(std::to_string(e.length));
      append_vector(row, e.final_state, state);
      row.push_back(e.started_at);
      row.push_back(e.ended_at);
      t.add(row);
    }
  return t.done();
}

// The device columns of the steps table: every name a step's reading flattens to, in the order
// first seen (a webcam's landmarks, distances, presence and frame; none for other devices), and
// each name's position among them. Readings are flattened again per row rather than kept: a long
// webcam session holds millions of cells.
struct DeviceColumns {
  std::vector<std::string> names;
  std::unordered_map<std::string, std::size_t> index;
};

DeviceColumns device_columns(const std::vector<BlockData>& data) {
  DeviceColumns columns;
  std::vector<std::pair<std::string, std::string>> cells;
  for (const BlockData& d : data)
    for (const EpisodeRecord& e : d.episodes)
      for (const StepRecord& s : e.steps) {
        if (s.device.is_null()) continue;
        cells.clear();
        flatten(s.device, "device", cells);
        for (const auto& cell : cells)
          if (columns.index.try_emplace(cell.first, columns.names.size()).second)
            columns.names.push_back(cell.first);
      }
  return columns;
}

// A step's reading in the device columns (empty cells where it has no such field).
void append_device(Row& row, const nlohmann::json& device, const DeviceColumns& columns) {
  const std::size_t first = row.size();
  row.resize(first + columns.names.size());
  if (device.is_null()) return;
  std::vector<std::pair<std::string, std::string>> cells;
  flatten(device, "device", cells);
  for (auto& [name, value] : cells) row[first + columns.index.at(name)] = std::move(value);
}

// One row per step, then a row holding the episode's final state (final = 1, empty command,
// action and device): the per-step layout `mimi score` and `mimi eval --csv` read.
CsvTable steps_table(const std::vector<BlockData>& data) {
  long state = 0, command = 0, action = 0;
  for (const BlockData& d : data)
    for (const EpisodeRecord& e : d.episodes) {
      state = std::max(state, static_cast<long>(e.final_state.size()));
      for (const StepRecord& s : e.steps) {
        state = std::max(state, static_cast<long>(s.state.size()));
        command = std::max(command, static_cast<long>(s.command.size()));
        action = std::max(action, static_cast<long>(s.action.size()));
      }
    }
  const DeviceColumns device = device_columns(data);
  Row header = {"episode_id", "block_id", "phase",    "episode_true_reward",
                "t",          "final",    "wall_time"};
  append_names(header, "state", state);
  append_names(header, "command", command);
  append_names(header, "action", action);
  header.insert(header.end(), device.names.begin(), device.names.end());
  Table t("steps.csv");
  t.header(header);
  const Eigen::VectorXd none;
  for (const BlockData& d : data)
    for (const EpisodeRecord& e : d.episodes) {
      const Row key = {std::to_string(e.id), std::to_string(e.block_id), d.block.phase,
                       csv_number(e.true_reward)};
      for (const StepRecord& s : e.steps) {
        Row row = key;
        row.push_back(std::to_string(s.t));
        row.push_back("0");
        row.push_back(csv_number(s.wall_time));
        append_vector(row, s.state, state);
        append_vector(row, s.command, command);
        append_vector(row, s.action, action);
        append_device(row, s.device, device);
        t.add(row);
      }
      Row row = key;
      row.push_back(std::to_string(e.length));
      row.push_back("1");
      row.push_back("");
      append_vector(row, e.final_state, state);
      append_vector(row, none, command);
      append_vector(row, none, action);
      append_device(row, nullptr, device);
      t.add(row);
    }
  return t.done();
}

// Long format, as stored: items 0..3 the Likert answers (1..7), item 4 the free text.
// submitted_by: "experimenter" when the dashboard's Submit gave the phase's answers (its
// experimenter_questionnaire event), else "participant".
CsvTable questionnaire_table(const std::vector<QuestionnaireRecord>& answers,
                             const std::vector<EventRecord>& events) {
  std::set<std::string> from_dashboard;
  for (const EventRecord& e : events)
    if (e.kind == "experimenter_questionnaire") {
      const nlohmann::json detail = nlohmann::json::parse(e.detail, nullptr, false);
      if (detail.is_object() && detail.value("phase", nlohmann::json()).is_string())
        from_dashboard.insert(detail["phase"].get<std::string>());
    }
  Table t("questionnaire.csv");
  t.header({"phase", "item", "question", "likert", "text", "submitted_by"});
  for (const QuestionnaireRecord& q : answers) {
    const std::string by = from_dashboard.count(q.phase) ? "experimenter" : "participant";
    for (std::size_t i = 0; i < q.likert.size() && i < kLikertItems.size(); ++i)
      t.add({q.phase, std::to_string(i), q.question(i), std::to_string(q.likert[i]), "", by});
    t.add({q.phase, std::to_string(kLikertItems.size()), q.question(kLikertItems.size()), "",
           q.text, by});
  }
  return t.done();
}

// What happened besides the episodes (pauses, aborts, a lost hand or stream, frame times), in the
// order recorded; detail as stored (JSON for most kinds).
CsvTable events_table(const std::vector<EventRecord>& events) {
  Table t("events.csv");
  t.header({"time", "kind", "detail"});
  for (const EventRecord& e : events) t.add({e.time, e.kind, e.detail});
  return t.done();
}
// The experimenter's notes, one a row, where the session was spelled out in columns: stage (or
// "after" the session, or "interrupted" between a kill and its resume), block (from 1) and
// episodes_done (recorded before the note), paused 0/1.
CsvTable notes_table(const std::vector<SessionNote>& notes) {
  Table t("notes.csv");
  t.header({"time", "text", "stage", "block", "episodes_done", "paused"});
  const auto cell = [](const nlohmann::json& where, const char* key) {
    if (!where.contains(key)) return std::string();
    const nlohmann::json& v = where[key];
    return v.is_string() ? v.get<std::string>() : v.dump();
  };
  for (const SessionNote& n : notes)
    t.add({n.time, n.text, cell(n.where, "stage"), cell(n.where, "block"),
           cell(n.where, "episodes_done"), n.where.value("paused", false) ? "1" : "0"});
  return t.done();
}
}  // namespace

std::string csv_number(double v) {
  if (std::isnan(v)) return "";
  char buf[32];
  const auto result = std::to_chars(buf, buf + sizeof buf, v);  // shortest exact round trip
  return std::string(buf, result.ptr);
}

std::string csv_line(const std::vector<std::string>& cells) {
  std::string line;
  for (std::size_t i = 0; i < cells.size(); ++i) {
    if (i) line += ',';
    const std::string& c = cells[i];
    if (c.find_first_of(",\"\r\n") == std::string::npos) {
      line += c;
      continue;
    }
    line += '"';
    for (const char ch : c) {
      if (ch == '"') line += '"';
      line += ch;
    }
    line += '"';
  }
  line += '\n';
  return line;
}

std::vector<CsvTable> export_tables(const Recorder& recorder) {
  std::vector<BlockData> data;
  for (BlockRecord& b : recorder.blocks()) {
    std::vector<EpisodeRecord> episodes = recorder.episodes(b.id, true);
    data.push_back({std::move(b), std::move(episodes)});
  }
  std::vector<CsvTable> out;
  out.push_back(session_table(recorder.session()));
  out.push_back(blocks_table(data));
  out.push_back(episodes_table(data));
  out.push_back(steps_table(data));
  const std::vector<EventRecord> events = recorder.event_records();
  out.push_back(questionnaire_table(recorder.questionnaires(), events));
  out.push_back(events_table(events));
  out.push_back(notes_table(notes_of(recorder)));
  return out;
}

}  // namespace mimi
