// Short simulated cursor sessions for the CLI tests: a few blocks of a few episodes, scored with
// few estimator steps, so a session takes well under a second.
#pragma once

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <string>

#include "support/run_mimi.h"

namespace mimi::testing {

// practice 1 x 3 episodes, phase A 2 blocks, phase B 3 blocks of 3 episodes.
inline std::string write_short_session_config(const std::filesystem::path& dir) {
  const auto path = dir / "short_session.json";
  std::ofstream(path) << R"({"task": "cursor", "practice_episodes": 1, "episodes_per_block": 3,
    "phase_a_interfaces": 2, "phase_b_interfaces": 3, "n_initial": 2, "estimator_steps": 50,
    "estimator_seeds": 1, "threads": 1})";
  return path.string();
}

// Runs `mimi sim` to dir/name.sqlite; extra is passed on (e.g. "--user-intuitive-angle 1").
inline std::string simulate_short_session(const std::filesystem::path& dir, const std::string& name,
                                          int seed, const std::string& extra = "") {
  const std::string out = (dir / (name + ".sqlite")).string();
  const CommandResult r = run_mimi("sim --config " + write_short_session_config(dir) + " --seed " +
                                   std::to_string(seed) + " " + extra + " --out " + out);
  EXPECT_EQ(r.status, 0) << r.err;
  return out;
}

}  // namespace mimi::testing
