#include "engine/study_config.h"

#include <spdlog/fmt/fmt.h>

#include <filesystem>
#include <fstream>
#include <functional>
#include <map>
#include <stdexcept>

#include "engine/interface.h"
#include "engine/json_file.h"
#include "estimator/transition_dataset.h"
#include "optimizer/bayes_optimizer.h"

namespace mimi {

StudyConfig default_study_config(const std::string& task) {
  StudyConfig c;
  c.task = task;
  if (task == "cursor") return c;
  if (task == "lander") {
    c.practice_episodes = 5;
    c.practice_params = Eigen::VectorXd::Zero(8);
    c.practice_params << 0.5, 0.5, 0.0, 0.0, 0.0, 0.0, 0.5, -0.5;
    c.phase_a_interfaces = 3;
    c.phase_b_interfaces = 20;
    c.n_initial = 3;
    c.step_period_ms = 20;
    return c;
  }
  throw std::invalid_argument("unknown task '" + task + "' (expected cursor or lander)");
}

namespace {
using Setter = std::function<void(StudyConfig&, const nlohmann::json&)>;

template <typename T>
T get(const nlohmann::json& value, const char* expected) {
  try {
    return value.get<T>();
  } catch (const nlohmann::json::exception&) {
    throw std::invalid_argument(std::string("expected ") + expected + ", got " + value.dump());
  }
}

Setter int_field(int StudyConfig::*field, int low, int high) {
  return [=](StudyConfig& c, const nlohmann::json& v) {
    if (!v.is_number_integer()) throw std::invalid_argument("expected an integer, got " + v.dump());
    const long long x = v.get<long long>();
    if (x < low || x > high)
      throw std::invalid_argument("must be in " + std::to_string(low) + ".." +
                                  std::to_string(high) + ", got " + v.dump());
    c.*field = static_cast<int>(x);
  };
}

Setter double_field(double StudyConfig::*field, double low, double high) {
  return [=](StudyConfig& c, const nlohmann::json& v) {
    const double x = get<double>(v, "a number");
    if (!(x >= low && x <= high))
      throw std::invalid_argument(
          fmt::format("must be in {:g}..{:g}, got {}", low, high, v.dump()));
    c.*field = x;
  };
}

const std::map<std::string, Setter>& setters() {
  static const std::map<std::string, Setter> table = {
      {"practice_episodes", int_field(&StudyConfig::practice_episodes, 0, 1000)},
      {"episodes_per_block", int_field(&StudyConfig::episodes_per_block, 1, 1000)},
      {"phase_a_interfaces", int_field(&StudyConfig::phase_a_interfaces, 0, 1000)},
      {"phase_b_interfaces", int_field(&StudyConfig::phase_b_interfaces, 0, 1000)},
      {"n_initial", int_field(&StudyConfig::n_initial, 0, 1000)},
      {"step_period_ms", int_field(&StudyConfig::step_period_ms, 1, 10000)},
      {"estimator_seeds", int_field(&StudyConfig::estimator_seeds, 1, 100)},
      {"estimator_steps", int_field(&StudyConfig::estimator_steps, 1, 1000000)},
      {"threads", int_field(&StudyConfig::threads, 0, 256)},
      {"rest_every_blocks", int_field(&StudyConfig::rest_every_blocks, 0, 1000)},
      {"practice_params",
       [](StudyConfig& c, const nlohmann::json& v) {
         const auto values = get<std::vector<double>>(v, "an array of numbers");
         c.practice_params =
             Eigen::Map<const Eigen::VectorXd>(values.data(), static_cast<long>(values.size()));
       }},
      {"order",
       [](StudyConfig& c, const nlohmann::json& v) {
         const auto s = get<std::string>(v, "a string");
         if (s != "participant" && s != "AB" && s != "BA")
           throw std::invalid_argument("expected \"participant\", \"AB\" or \"BA\", got " +
                                       v.dump());
         c.order = s;
       }},
      {"acquisition",
       [](StudyConfig& c, const nlohmann::json& v) {
         const auto s = get<std::string>(v, "a string");
         parse_acquisition_choice(s);  // throws on an unknown name
         c.acquisition = s;
       }},
      {"delta",
       [](StudyConfig& c, const nlohmann::json& v) {
         const std::string s = v.is_number_integer() ? std::to_string(v.get<long long>())
                                                     : get<std::string>(v, "an integer or \"end\"");
         parse_delta(s);  // throws on anything but a positive integer or "end"
         c.delta = s;
       }},
      {"between_block_seconds", double_field(&StudyConfig::between_block_seconds, 0.0, 3600.0)},
      {"rest_min_seconds", double_field(&StudyConfig::rest_min_seconds, 0.0, 3600.0)},
      {"text_scale", double_field(&StudyConfig::text_scale, kMinTextScale, kMaxTextScale)},
      {"questionnaire",
       [](StudyConfig& c, const nlohmann::json& v) {
         c.questionnaire = get<bool>(v, "true or false");
       }},
  };
  return table;
}

// The texts inline, or from a file named relative to the config's folder (source, when it is a
// file).
ParticipantTexts parse_participant_texts(const nlohmann::json& value, const std::string& source) {
  if (!value.is_string()) {
    try {
      return ParticipantTexts::parse(value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(source + ": participant_texts: " + e.what());
    }
  }
  std::filesystem::path path = value.get<std::string>();
  if (path.empty())
    throw std::invalid_argument(source +
                                ": participant_texts: an empty file name (leave the key out for "
                                "English)");
  if (path.is_relative() && std::filesystem::is_regular_file(source))
    path = std::filesystem::path(source).parent_path() / path;
  if (!std::filesystem::is_regular_file(path))
    throw std::invalid_argument(source + ": participant_texts: cannot read " + path.string());
  return ParticipantTexts::load(path.string());
}
}  // namespace

StudyConfig parse_study_config(const nlohmann::json& json, const std::string& source) {
  if (!json.is_object()) throw std::invalid_argument(source + ": a study config is a JSON object");
  std::string task = "cursor";
  if (json.contains("task")) {
    if (!json["task"].is_string())
      throw std::invalid_argument(source + ": task: expected a string");
    task = json["task"].get<std::string>();
  }
  StudyConfig config;
  try {
    config = default_study_config(task);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": task: " + e.what());
  }
  for (const auto& [key, value] : json.items()) {
    if (key == "task" || key.starts_with("_")) continue;  // "_comment" and the like
    if (key == "participant_texts") {
      config.texts = parse_participant_texts(value, source);
      continue;
    }
    const auto it = setters().find(key);
    if (it == setters().end()) throw std::invalid_argument(source + ": unknown key '" + key + "'");
    try {
      it->second(config, value);
    } catch (const std::invalid_argument& e) {
      throw std::invalid_argument(source + ": " + key + ": " + e.what());
    }
  }
  try {
    const std::unique_ptr<Interface> interface = make_task_interface(task);
    interface->set_params(config.practice_params);  // the size and the bounds
    // An angle is wrapped by the interface, but one typed outside a turn (90, in degrees) is
    // refused here rather than taken as 90 rad.
    const ParamSpace& space = interface->space();
    for (int i = 0; i < space.size(); ++i)
      if (space.dims[i].periodic && (config.practice_params[i] < space.dims[i].low ||
                                     config.practice_params[i] >= space.dims[i].high))
        throw std::invalid_argument(fmt::format("{} = {:g} is outside [{:g}, {:g}) (radians)",
                                                space.dims[i].name, config.practice_params[i],
                                                space.dims[i].low, space.dims[i].high));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(source + ": practice_params: " + e.what());
  }
  if (config.n_initial > config.phase_b_interfaces && config.phase_b_interfaces > 0)
    throw std::invalid_argument(source + ": n_initial: larger than phase_b_interfaces");
  return config;
}

StudyConfig load_study_config(const std::string& path) {
  return parse_study_config(read_json_file(path, "a study config"), path);
}

nlohmann::json to_json(const StudyConfig& c) {
  nlohmann::json j = {
      {"task", c.task},
      {"practice_episodes", c.practice_episodes},
      {"practice_params", std::vector<double>(c.practice_params.data(),
                                              c.practice_params.data() + c.practice_params.size())},
      {"episodes_per_block", c.episodes_per_block},
      {"phase_a_interfaces", c.phase_a_interfaces},
      {"phase_b_interfaces", c.phase_b_interfaces},
      {"n_initial", c.n_initial},
      {"order", c.order},
      {"acquisition", c.acquisition},
      {"between_block_seconds", c.between_block_seconds},
      {"step_period_ms", c.step_period_ms},
      {"questionnaire", c.questionnaire},
      {"rest_every_blocks", c.rest_every_blocks},
      {"rest_min_seconds", c.rest_min_seconds},
      {"text_scale", c.text_scale},
      {"estimator_seeds", c.estimator_seeds},
      {"estimator_steps", c.estimator_steps},
      {"delta", c.delta},
      {"threads", c.threads}};
  if (!c.texts.is_english()) j["participant_texts"] = c.texts.to_json();
  return j;
}

std::string phase_order(const StudyConfig& config, int participant) {
  if (config.order != "participant") return config.order;
  return participant % 2 == 0 ? "AB" : "BA";
}

}  // namespace mimi
