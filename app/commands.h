// The mimi subcommands. Each add_*_command registers its CLI11 subcommand and returns what
// main() runs once parsing picked it.
#pragma once

#include <CLI/CLI.hpp>
#include <charconv>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <functional>
#include <nlohmann/json.hpp>
#include <numbers>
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

// Accepts a finite number from min to max. CLI11's Range lets "nan" through (no comparison with
// NaN fails), and a NaN angle or period would run into the session before anything noticed it.
inline CLI::Validator finite_range(double min, double max) {
  char range[64], help[64];
  std::snprintf(range, sizeof range, "from %g to %g", min, max);
  std::snprintf(help, sizeof help, "FLOAT in [%g - %g]", min, max);
  const std::string wanted = range;
  return CLI::Validator(
      [min, max, wanted](std::string& value) -> std::string {
        double parsed = 0.0;
        const char* end = value.data() + value.size();
        const auto [ptr, ec] = std::from_chars(value.data(), end, parsed);
        const bool ok = !value.empty() && ec == std::errc() && ptr == end &&
                        std::isfinite(parsed) && parsed >= min && parsed <= max;
        return ok ? "" : value + " is not a number " + wanted;
      },
      help);
}

// An angle in radians, at most one turn either way (a value in degrees is refused, not wrapped).
inline CLI::Validator angle_range() {
  return finite_range(-2.0 * std::numbers::pi, 2.0 * std::numbers::pi);
}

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
