// A recording as plain CSV tables (session, blocks, episodes, steps, questionnaire, events, notes)
// that pandas, R and spreadsheets read as they are: a header line, comma-separated, RFC 4180
// quoting, numbers that read back to the same doubles, empty cells for missing values, 0/1 for
// booleans, and vectors flattened into numbered columns (state_0, state_1, ...). README.md
// ("mimi export") documents every column.
#pragma once

#include <string>
#include <vector>

#include "engine/recorder.h"

namespace mimi {

struct CsvTable {
  std::string file;  // e.g. "steps.csv"
  std::string text;  // header and rows
  long rows = 0;     // data rows
};

// The seven tables, in the order session, blocks, episodes, steps, questionnaire, events, notes.
std::vector<CsvTable> export_tables(const Recorder& recorder);

// One CSV line (with its newline), cells quoted where they hold a comma, a quote or a line break.
std::string csv_line(const std::vector<std::string>& cells);
// The shortest text that reads back to exactly v ("" for NaN, which no recording holds).
std::string csv_number(double v);

}  // namespace mimi
