// mimi bench WHAT: performance figures as one JSON report per library.
#include <map>
#include <memory>

#include "app/cli_util.h"
#include "app/commands.h"

namespace mimi {

namespace {
struct BenchOptions {
  std::string what;
  bool json = false;
};

const std::map<std::string, std::function<nlohmann::json()>>& benchmarks() {
  static const std::map<std::string, std::function<nlohmann::json()>> table = {
      {"envs", bench_envs},
      {"estimator", bench_estimator},
      {"optimizer", bench_optimizer},
      {"hands", bench_hands},
  };
  return table;
}
}  // namespace

Subcommand add_bench_command(CLI::App& app) {
  auto opts = std::make_shared<BenchOptions>();
  CLI::App* sub =
      app.add_subcommand("bench", "Measure performance: mimi bench envs|estimator|optimizer|hands");
  std::vector<std::string> names;
  for (const auto& [name, fn] : benchmarks()) names.push_back(name);
  sub->add_option("benchmark", opts->what, "Which benchmark to run")
      ->required()
      ->check(CLI::IsMember(names));
  sub->add_flag("--json", opts->json, "Print one JSON object on stdout");
  return {sub, [opts] {
            print_report(benchmarks().at(opts->what)(), opts->json);
            return 0;
          }};
}

}  // namespace mimi
