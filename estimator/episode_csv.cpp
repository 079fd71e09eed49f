#include "estimator/episode_csv.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <optional>
#include <set>
#include <stdexcept>

#include "estimator/csv_line.h"

namespace mimi {

namespace {
// The number in a cell, or why it is not one.
std::optional<float> parse_number(const std::string& cell, std::string& why) {
  if (cell.empty()) {
    why = "empty cell";
    return std::nullopt;
  }
  double v = 0.0;
  const char* last = cell.data() + cell.size();
  const auto [ptr, ec] = std::from_chars(cell.data(), last, v);
  if (ec == std::errc::result_out_of_range ||
      (ec == std::errc() && ptr == last && !std::isfinite(v))) {
    why = "'" + cell + "' is NaN, Inf or out of range";
    return std::nullopt;
  }
  if (ec != std::errc() || ptr != last) {
    why = "'" + cell + "' is not a number";
    return std::nullopt;
  }
  const float f = static_cast<float>(v);
  if (!std::isfinite(f)) {
    why = "'" + cell + "' is out of float range";
    return std::nullopt;
  }
  return f;
}

struct Column {
  std::string name;
  size_t index;
};

std::vector<Column> find_columns(const std::vector<std::string>& header,
                                 const std::vector<std::string>& names, const std::string& path) {
  std::vector<Column> out;
  for (const std::string& name : names) {
    size_t i = 0;
    while (i < header.size() && header[i] != name) ++i;
    if (i == header.size()) {
      std::string all;
      for (const auto& h : header) all += (all.empty() ? "" : ", ") + h;
      throw std::invalid_argument(path + ": column '" + name + "' not found (columns: " + all +
                                  ")");
    }
    if (std::find(header.begin() + i + 1, header.end(), name) != header.end())
      throw std::invalid_argument(path + ": column '" + name +
                                  "' appears more than once in the header: which one is meant?");
    out.push_back({name, i});
  }
  return out;
}

CsvEpisodes read_csv(const std::string& path, const std::vector<std::string>& x_columns,
                     const std::vector<std::string>& s_columns, const std::string& episode_column,
                     const std::vector<std::string>& label_columns) {
  std::error_code ec;
  if (!std::filesystem::exists(path, ec)) throw std::invalid_argument(path + ": no such file");
  if (!std::filesystem::is_regular_file(path, ec))
    throw std::invalid_argument(path + ": not a regular file");
  std::ifstream in(path);
  if (!in) throw std::invalid_argument(path + ": cannot be opened");
  std::string line;
  if (std::getline(in, line)) strip_byte_order_mark(line);
  if (!in || blank_csv_line(line))
    throw std::invalid_argument(path + ": empty file (a header line is needed)");
  const std::vector<std::string> header = split_csv_line(line);
  const std::vector<Column> xs = find_columns(header, x_columns, path);
  const std::vector<Column> ss = find_columns(header, s_columns, path);
  for (const std::string& x : x_columns)
    if (std::find(s_columns.begin(), s_columns.end(), x) != s_columns.end())
      throw std::invalid_argument(path + ": column '" + x +
                                  "' is named as both a command and a state (--x and --s)");
  const Column ep_col = find_columns(header, {episode_column}, path)[0];
  const std::vector<Column> label_cols = find_columns(header, label_columns, path);

  CsvEpisodes out;
  std::set<std::string> finished;  // episodes already closed
  // The episode being read, row by row; its last row's command is dropped at the end.
  std::vector<std::vector<float>> commands, states;
  std::string current, pending_error;  // pending: a bad command cell, fatal unless the row is last
  std::vector<std::string> labels(label_cols.size());  // the episode's, empty until seen
  auto close_episode = [&] {
    if (states.empty()) return;
    for (size_t c = 0; c < label_cols.size(); ++c)
      if (labels[c].empty())
        throw std::invalid_argument(path + ", episode '" + current + "', column '" +
                                    label_cols[c].name + "': every cell is empty");
    EpisodeData e;
    const long steps = static_cast<long>(states.size()) - 1;
    e.commands.resize(steps, static_cast<long>(xs.size()));
    e.states.resize(steps + 1, static_cast<long>(ss.size()));
    for (long t = 0; t <= steps; ++t) {
      for (size_t c = 0; c < ss.size(); ++c) e.states(t, c) = states[t][c];
      if (t < steps)
        for (size_t c = 0; c < xs.size(); ++c) e.commands(t, c) = commands[t][c];
    }
    out.episodes.push_back(std::move(e));
    out.ids.push_back(current);
    out.labels.push_back(labels);
    finished.insert(current);
    commands.clear();
    states.clear();
    pending_error.clear();
    labels.assign(label_cols.size(), "");
  };

  for (long line_no = 2; std::getline(in, line); ++line_no) {
    if (blank_csv_line(line)) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    const std::string where = path + " line " + std::to_string(line_no);
    if (cells.size() != header.size())
      throw std::invalid_argument(where + ": " + std::to_string(cells.size()) +
                                  " cells, the header has " + std::to_string(header.size()));
    const std::string& id = cells[ep_col.index];
    if (id.empty())
      throw std::invalid_argument(where + ", column '" + episode_column + "': empty cell");
    if (id != current || states.empty()) {
      close_episode();
      if (finished.count(id))
        throw std::invalid_argument(where + ": episode '" + id +
                                    "' appears again after other episodes; rows of an episode "
                                    "must be contiguous");
      current = id;
    } else if (!pending_error.empty()) {
      throw std::invalid_argument(pending_error);  // that command was not the episode's last
    }
    for (size_t c = 0; c < label_cols.size(); ++c) {
      const std::string& value = cells[label_cols[c].index];
      if (value.empty()) continue;
      if (labels[c].empty())
        labels[c] = value;
      else if (value != labels[c])
        throw std::invalid_argument(where + ", column '" + label_cols[c].name + "': '" + value +
                                    "' differs from '" + labels[c] + "' earlier in episode '" + id +
                                    "' (it must hold one value per episode)");
    }
    std::string why;
    std::vector<float> s_row, x_row;
    for (const Column& c : ss) {
      const auto v = parse_number(cells[c.index], why);
      if (!v) throw std::invalid_argument(where + ", column '" + c.name + "': " + why);
      s_row.push_back(*v);
    }
    for (const Column& c : xs) {
      const auto v = parse_number(cells[c.index], why);
      if (!v && pending_error.empty()) pending_error = where + ", column '" + c.name + "': " + why;
      x_row.push_back(v.value_or(0.0f));
    }
    states.push_back(std::move(s_row));
    commands.push_back(std::move(x_row));
    ++out.rows;
  }
  close_episode();
  if (out.rows == 0) throw std::invalid_argument(path + ": no data rows after the header");
  return out;
}

}  // namespace

CsvEpisodes read_episode_csv(const std::string& path, const std::vector<std::string>& x_columns,
                             const std::vector<std::string>& s_columns,
                             const std::string& episode_column,
                             const std::vector<std::string>& label_columns) {
  try {
    return read_csv(path, x_columns, s_columns, episode_column, label_columns);
  } catch (const std::invalid_argument& e) {
    // The errors quote cells and column names, which in a damaged file hold any bytes: control
    // bytes (a line feed, an escape) would break the one line or the terminal.
    std::string why = e.what();
    for (char& c : why)
      if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
    throw std::invalid_argument(why);
  }
}

std::vector<std::string> split_column_list(const std::string& list, const std::string& what) {
  std::vector<std::string> names = split_csv_line(list);
  for (const auto& n : names)
    if (n.empty()) throw std::invalid_argument(what + ": empty column name in '" + list + "'");
  return names;
}

}  // namespace mimi
