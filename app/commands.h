// The mimi subcommands. Each add_*_command registers its CLI11 subcommand and returns what
// main() runs once parsing picked it.
#pragma once

#include <CLI/CLI.hpp>
#include <algorithm>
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
  // Seven digits: with six, -6.28319 (outside a turn) was said to be outside "-6.28319 to ...".
  std::snprintf(range, sizeof range, "from %.7g to %.7g", min, max);
  std::snprintf(help, sizeof help, "FLOAT in [%.7g - %.7g]", min, max);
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

// Two checks for every option of app and its subcommands:
// - a whole number is read in decimal: CLI11 alone takes "010" as octal 8 and "0x10" as 16, so a
//   participant typed as 010 was recorded as participant 8. "010" is 10; "0x10" is refused;
// - a flag's text is not empty: `--config ''` ran the default protocol, `--user ''` its user.
inline void check_option_values(CLI::App& app) {
  const CLI::Validator decimal(
      [](std::string& value) -> std::string {
        const std::size_t sign = !value.empty() && (value[0] == '-' || value[0] == '+');
        if (value.size() == sign ||
            value.find_first_not_of("0123456789", sign) != std::string::npos)
          return (value.empty() ? std::string("an empty value") : value) + " is not a whole number";
        const std::size_t first = std::min(value.find_first_not_of('0', sign), value.size() - 1);
        value = value.substr(0, sign) + value.substr(first);
        return "";
      },
      "");
  const CLI::Validator not_empty(
      [](const std::string& value) { return value.empty() ? "an empty value" : ""; }, "");
  const auto is = [](const std::string& type, const char* name) {
    return type == name || type.starts_with(std::string(name) + ":");
  };
  for (CLI::Option* option : app.get_options()) {
    const std::string type = option->get_type_name();
    if (is(type, "INT") || is(type, "UINT")) option->transform(decimal);
    if (is(type, "TEXT") && option->nonpositional()) option->check(not_empty);
  }
  for (CLI::App* sub : app.get_subcommands([](CLI::App*) { return true; }))
    check_option_values(*sub);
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
