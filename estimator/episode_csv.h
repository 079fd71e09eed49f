// Reading recorded episodes from a per-step CSV file with a header: one row per step holding the
// state at t and the command given at t; an episode's last row holds its final state (its command
// cells are ignored and may be empty). Rows of one episode are contiguous.
#pragma once

#include <string>
#include <vector>

#include "estimator/transition_dataset.h"

namespace mimi {

struct CsvEpisodes {
  std::vector<EpisodeData> episodes;
  std::vector<std::string> ids;  // the episode column's value of each
  // Per episode, its value of each label column asked for (in the order asked).
  std::vector<std::vector<std::string>> labels;
  long rows = 0;  // data rows read
};

// Throws std::invalid_argument with one line naming the file, and the line and column at fault:
// missing file, missing column, ragged row, empty or non-numeric cell, NaN or Inf, an episode
// whose rows are not contiguous.
// A label column (a condition, a per-episode reward) holds one value per episode, as text: its
// non-empty cells within an episode must agree, and at least one must be non-empty (so a dataset
// may give it on every row or on one). Disagreeing or missing values are errors too.
CsvEpisodes read_episode_csv(const std::string& path, const std::vector<std::string>& x_columns,
                             const std::vector<std::string>& s_columns,
                             const std::string& episode_column,
                             const std::vector<std::string>& label_columns = {});

// "a, b,c" -> {"a", "b", "c"}; throws std::invalid_argument for an empty list or name.
std::vector<std::string> split_column_list(const std::string& list, const std::string& what);

}  // namespace mimi
