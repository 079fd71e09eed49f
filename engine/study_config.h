// A study protocol (DESIGN.md "Protocol"), read from JSON. Defaults are the paper's studies;
// assets/cursor_study.json and assets/lander_study.json spell them out.
#pragma once

#include <Eigen/Core>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/participant_texts.h"

namespace mimi {

inline constexpr double kMinTextScale = 0.5, kMaxTextScale = 3.0;  // text_scale's range

struct StudyConfig {
  std::string task = "cursor";
  int practice_episodes = 10;
  Eigen::VectorXd practice_params = Eigen::VectorXd::Zero(1);  // the identity interface
  int episodes_per_block = 10;
  int phase_a_interfaces = 5;   // random interfaces
  int phase_b_interfaces = 30;  // MIMI: n_initial random, then GP-proposed
  int n_initial = 5;
  std::string order = "participant";   // "participant" (even: AB, odd: BA), "AB" or "BA"
  std::string acquisition = "random";  // random | ei | pi | lcb | hedge
  double between_block_seconds = 2.0;  // the pause screen between blocks, for people
  int step_period_ms = 75;             // one step every this many ms, for people
  bool questionnaire = true;           // after each phase
  // A rest the participant ends (Start or the space bar) after every this many blocks of phases
  // A and B, counted across both, except where a phase ends (its questionnaire is a break); 0:
  // none, as in the paper.
  int rest_every_blocks = 0;
  // The shortest rest: the participant can go on only after this many seconds (0: at once).
  double rest_min_seconds = 0.0;
  // What the participant reads: "participant_texts" is a translation's file (relative to the
  // config's folder) or the object itself; the recording keeps the texts themselves.
  ParticipantTexts texts;
  // The participant screens' text (and layout) at this many times its usual size: for a large
  // or distant monitor, or a participant who needs larger type.
  double text_scale = 1.0;
  // Online scoring of each block.
  int estimator_seeds = 2;
  int estimator_steps = 1000;
  std::string delta = "1";  // integer or "end"
  int threads = 0;          // worker threads; 0: all cores
};

// The paper's defaults for a task ("cursor" or "lander"); throws std::invalid_argument otherwise.
StudyConfig default_study_config(const std::string& task);

// Reads a config: its "task" picks the defaults, then every other key overrides one. Throws
// std::invalid_argument naming `source` and the key at fault for an unknown key, a wrong type or
// a value out of range.
StudyConfig parse_study_config(const nlohmann::json& json, const std::string& source);
StudyConfig load_study_config(const std::string& path);

nlohmann::json to_json(const StudyConfig& config);

// "AB" or "BA" for a participant under config.order.
std::string phase_order(const StudyConfig& config, int participant);

}  // namespace mimi
