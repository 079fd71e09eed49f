// The mimi subcommands. Each add_*_command registers its CLI11 subcommand and returns what
// main() runs once parsing picked it.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cstdint>
#include <functional>
#include <nlohmann/json.hpp>
#include <string>

namespace mimi {

struct Subcommand {
  CLI::App* cli = nullptr;
  std::function<int()> run;  // returns the process exit status
};

// Accepts a whole number from 0 to 2^64 - 1. CLI11 alone reads "-5" into an unsigned option as
// 2^64 - 5, and its NonNegativeNumber names the largest double in its message.
inline const CLI::Validator kUnsigned64(
    [](std::string& value) -> std::string {
      std::uint64_t parsed = 0;
      const char* end = value.data() + value.size();
      const auto [ptr, ec] = std::from_chars(value.data(), end, parsed);
      const bool whole = !value.empty() && value[0] != '-' && ec == std::errc() && ptr == end;
      return whole ? "" : value + " is not a whole number from 0 to 2^64 - 1";
    },
    "");

Subcommand add_pilot_command(CLI::App& app);
Subcommand add_render_command(CLI::App& app);
Subcommand add_bench_command(CLI::App& app);
Subcommand add_score_command(CLI::App& app);
Subcommand add_propose_command(CLI::App& app);
Subcommand add_sim_command(CLI::App& app);
Subcommand add_study_command(CLI::App& app);
Subcommand add_replay_command(CLI::App& app);
Subcommand add_eval_command(CLI::App& app);
Subcommand add_export_command(CLI::App& app);
Subcommand add_hands_command(CLI::App& app);
Subcommand add_send_command(CLI::App& app);
Subcommand add_texts_command(CLI::App& app);
Subcommand add_note_command(CLI::App& app);
Subcommand add_sessions_command(CLI::App& app);

// Benchmarks behind `mimi bench WHAT`; each returns its JSON report.
nlohmann::json bench_envs();
nlohmann::json bench_estimator();
nlohmann::json bench_optimizer();
nlohmann::json bench_hands();

}  // namespace mimi
