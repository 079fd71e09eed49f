// mimi export: a recording's tables as CSV files (session, blocks, episodes, steps,
// questionnaire, events, notes) for pandas, R or a spreadsheet. README.md ("mimi export") documents
// the columns.
#include <spdlog/spdlog.h>

#include <chrono>
#include <filesystem>
#include <memory>

#include "app/cli_util.h"
#include "app/commands.h"
#include "engine/path_kind.h"
#include "engine/recorder.h"
#include "engine/recording_export.h"

namespace mimi {

namespace {
struct ExportOptions {
  std::string recording;
  std::string out;
  bool force = false;
  bool json = false;
};

constexpr const char* kTableFiles[] = {"session.csv", "blocks.csv",        "episodes.csv",
                                       "steps.csv",   "questionnaire.csv", "events.csv",
                                       "notes.csv"};

// Refuses before anything is written, so a refusal leaves DIR as it was.
void check_destination(const std::filesystem::path& dir, bool force) {
  const PathKind kind = path_kind(dir.string());
  if (kind != PathKind::nothing && kind != PathKind::folder)
    throw UsageError("--out " + dir.string() + " exists and is not a folder");
  // Checked for every table before any is written: a refusal leaves no half-written set.
  for (const char* file : kTableFiles) {
    const PathKind table = path_kind((dir / file).string());
    if (table == PathKind::nothing) continue;
    if (table != PathKind::regular_file)
      throw UsageError("--out " + dir.string() + ": " + (dir / file).string() +
                       " is not a file (a folder or a device has that name)");
    if (!force)
      throw UsageError("--out " + dir.string() + " already holds " + file +
                       "; pass --force to replace the tables");
  }
}

int run_export(const ExportOptions& o) {
  const auto start = std::chrono::steady_clock::now();
  const Recorder recorder = Recorder::open_to_read(o.recording);
  std::filesystem::path dir(o.out);
  if (!dir.has_filename()) dir = dir.parent_path();  // "out/" names the folder out
  require_folder_of("--out", dir.string());          // a typo must not make a tree of folders
  check_destination(dir, o.force);
  const std::vector<CsvTable> tables = export_tables(recorder);
  std::error_code ec;
  if (path_kind(dir.string()) == PathKind::nothing) std::filesystem::create_directory(dir, ec);
  if (ec) throw UsageError("--out " + dir.string() + ": cannot create the folder: " + ec.message());
  // Each file appears whole or not at all (written beside its name, then renamed).
  nlohmann::json rows = nlohmann::json::object();
  for (const CsvTable& t : tables) {
    write_file_atomically((dir / t.file).string(), t.text);
    rows[t.file] = t.rows;
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("exported {} to {} in {:.2f} s", o.recording, dir.string(), seconds);
  print_report(
      {{"recording", o.recording}, {"out", dir.string()}, {"rows", rows}, {"seconds", seconds}},
      o.json);
  return 0;
}
}  // namespace

Subcommand add_export_command(CLI::App& app) {
  auto o = std::make_shared<ExportOptions>();
  CLI::App* sub = app.add_subcommand("export",
                                     "Write a recording's tables as CSV files: session, blocks, "
                                     "episodes, steps, questionnaire, events, notes");
  sub->add_option("recording", o->recording, "Recording (.sqlite)")->required();
  sub->add_option("--out", o->out,
                  "Folder for the CSV files (created if missing, in a folder that exists)")
      ->required();
  sub->add_flag("--force", o->force, "Replace tables already in the folder");
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {sub, [o] { return run_export(*o); }};
}

}  // namespace mimi
