// mimi propose: the next parameters to evaluate, from a parameter space and a history of rewards.
// With it a lab drives its own apparatus with MIMI's optimizer, one call per evaluation.
//
// The call is stateless: the optimizer is rebuilt from --seed and the history by replaying it
// (one ask, then the row's tell, per row). A history made of this command's own proposals
// therefore gets exactly the proposal an uninterrupted in-process optimizer would make next, and
// gp_hedge's gains are rebuilt on the way.
#include <spdlog/spdlog.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <memory>
#include <sstream>

#include "app/cli_util.h"
#include "app/commands.h"
#include "engine/json_file.h"
#include "estimator/csv_line.h"
#include "optimizer/bayes_optimizer.h"

namespace mimi {

namespace {

struct ProposeOptions {
  std::string space_path;
  std::string history_path;
  std::string acq = "random";
  int n_initial = 5;
  std::uint64_t seed = 0;
  bool json = false;
};

ParamSpace read_space(const std::string& path) {
  const nlohmann::json j = read_json_file(path, "a parameter space");
  ParamSpace space;
  try {
    space = param_space_from_json(j);
  } catch (const std::invalid_argument& e) {
    throw UsageError(path + ": " + e.what());
  }
  for (const ParamDim& d : space.dims)
    if (d.name == "reward")
      throw UsageError(path +
                       ": a dimension may not be called 'reward' (the history's reward column)");
  return space;
}

// HISTORY.csv: a header naming every dimension and `reward` (other columns are ignored), then one
// row per evaluation. Blank lines are skipped. Errors name the line and the column.
std::vector<Observation> read_history(const std::string& path, const ParamSpace& space) {
  std::string text = read_regular_file(path, "a history");
  strip_byte_order_mark(text);
  std::istringstream in(text);
  std::string line;
  int line_no = 0;
  std::vector<std::string> header;
  while (header.empty() && std::getline(in, line)) {
    ++line_no;
    if (!blank_csv_line(line)) header = split_csv_line(line);
  }
  if (header.empty()) return {};  // an empty history: the first proposal is random

  std::vector<std::string> wanted;
  for (const ParamDim& d : space.dims) wanted.push_back(d.name);
  wanted.push_back("reward");
  std::vector<int> column;
  for (const std::string& name : wanted) {
    const auto it = std::find(header.begin(), header.end(), name);
    if (it == header.end())
      throw UsageError(path + ": missing column '" + name + "' in the header");
    if (std::find(it + 1, header.end(), name) != header.end())
      throw UsageError(path + ": column '" + name +
                       "' appears more than once in the header: which one is meant?");
    column.push_back(static_cast<int>(it - header.begin()));
  }

  std::vector<Observation> history;
  while (std::getline(in, line)) {
    ++line_no;
    if (blank_csv_line(line)) continue;
    const std::vector<std::string> cells = split_csv_line(line);
    const std::string at = path + ": line " + std::to_string(line_no);
    if (cells.size() != header.size())
      throw UsageError(at + ": " + std::to_string(cells.size()) + " cells, the header has " +
                       std::to_string(header.size()));
    Observation o;
    o.params.resize(space.size());
    for (std::size_t k = 0; k < wanted.size(); ++k) {
      const std::string& cell = cells[column[k]];
      char* end = nullptr;
      const double v = std::strtod(cell.c_str(), &end);
      if (cell.empty() || end != cell.c_str() + cell.size())
        throw UsageError(at + ", column '" + wanted[k] + "': '" + cell + "' is not a number");
      if (!std::isfinite(v))
        throw UsageError(at + ", column '" + wanted[k] + "': " + cell + " is not a finite number");
      if (k + 1 < wanted.size())
        o.params[static_cast<int>(k)] = v;
      else
        o.reward = v;
    }
    for (int i = 0; i < space.size(); ++i) {
      const ParamDim& d = space.dims[i];
      if (!d.periodic && (o.params[i] < d.low || o.params[i] > d.high)) {
        std::ostringstream msg;
        msg << at << ", column '" << d.name << "': " << cells[column[i]] << " is outside [" << d.low
            << ", " << d.high << "]";
        throw UsageError(msg.str());
      }
    }
    history.push_back(o);
  }
  return history;
}

nlohmann::json optional_number(const std::optional<double>& v) {
  return v ? nlohmann::json(*v) : nlohmann::json(nullptr);
}

int run_propose(const ProposeOptions& opts) {
  const ParamSpace space = read_space(opts.space_path);
  const std::vector<Observation> history = read_history(opts.history_path, space);
  BayesOptions options;
  options.acquisition = parse_acquisition_choice(opts.acq);
  options.n_initial = opts.n_initial;
  options.seed = opts.seed;

  const auto start = std::chrono::steady_clock::now();
  BayesOptimizer bo(space, options);
  for (const Observation& o : history) {
    bo.ask();
    bo.tell(o.params, o.reward);
  }
  const Proposal p = bo.ask();
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  spdlog::info("propose: {} observations, acquisition {}, {:.1f} ms", history.size(), p.acquisition,
               1e3 * seconds);

  print_report({{"params", std::vector<double>(p.params.begin(), p.params.end())},
                {"acq", p.acquisition},
                {"predicted_mean", optional_number(p.predicted_mean)},
                {"predicted_std", optional_number(p.predicted_std)},
                {"seconds", seconds}},
               opts.json);
  return 0;
}

}  // namespace

Subcommand add_propose_command(CLI::App& app) {
  auto opts = std::make_shared<ProposeOptions>();
  CLI::App* sub = app.add_subcommand(
      "propose",
      "Propose the next parameters to evaluate: Bayesian optimisation of a reward (maximised)");
  sub->add_option("--space", opts->space_path,
                  "Parameter space JSON: {\"dims\": [{\"name\", \"low\", \"high\", \"periodic\"}]}")
      ->required();
  sub->add_option("--history", opts->history_path,
                  "CSV with one column per dimension name plus 'reward' (may be empty)")
      ->required();
  sub->add_option("--acq", opts->acq,
                  "Acquisition: random (one of ei/pi/lcb per proposal), ei, pi, lcb, hedge")
      ->check(CLI::IsMember({"random", "ei", "pi", "lcb", "hedge"}));
  sub->add_option("--n-initial", opts->n_initial, "Uniform random proposals before the GP is used")
      ->check(CLI::Range(0, 1000000));
  sub->add_option("--seed", opts->seed, "Random seed")->check(kUnsigned64);
  sub->add_flag("--json", opts->json, "Print one JSON object on stdout");
  return {sub, [opts] { return run_propose(*opts); }};
}

}  // namespace mimi
