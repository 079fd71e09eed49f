// `mimi propose` through the real binary: output, determinism, and one-line errors (exit 2).
#include <gtest/gtest.h>
#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>

#include "optimizer/bayes_optimizer.h"
#include "support/mutations.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

namespace fs = std::filesystem;

class ProposeCli : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("mimi_propose_test_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::create_directories(dir_);
    write("space.json",
          R"({"dims": [{"name": "theta", "low": 0, "high": 6.283185307179586, "periodic": true},
                       {"name": "w", "low": -1, "high": 1, "periodic": false}]})");
  }
  void TearDown() override { fs::remove_all(dir_); }

  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  void write(const std::string& name, const std::string& text) const {
    std::ofstream(path(name), std::ios::binary) << text;
  }
  static testing::CommandResult run(const std::string& args) {
    return testing::run_mimi("propose " + args);
  }
  std::string standard_args(const std::string& history = "history.csv") const {
    return "--space " + path("space.json") + " --history " + path(history);
  }
  // Expects exit status 2, nothing on stdout, one line on stderr containing `needle`.
  void expect_usage_error(const std::string& args, const std::string& needle) const {
    const testing::CommandResult r = run(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_TRUE(r.out.empty()) << r.out;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << r.err;
    EXPECT_NE(r.err.find(needle), std::string::npos) << "stderr: " << r.err << "wanted: " << needle;
  }

  fs::path dir_;
};

TEST_F(ProposeCli, EmptyHistoryGivesASeededRandomProposal) {
  for (const char* empty : {"", "theta,w,reward\n"}) {
    write("history.csv", empty);
    const testing::CommandResult a = run(standard_args() + " --seed 4 --json");
    ASSERT_EQ(a.status, 0) << a.err;
    const nlohmann::json j = nlohmann::json::parse(a.out);
    ASSERT_EQ(j["params"].size(), 2u);
    const double theta = j["params"][0], w = j["params"][1];
    EXPECT_TRUE(theta >= 0 && theta < 2 * M_PI && w >= -1 && w <= 1);
    EXPECT_EQ(j["acq"], "initial");
    EXPECT_TRUE(j["predicted_mean"].is_null());
    EXPECT_TRUE(j["predicted_std"].is_null());
    EXPECT_GE(j["seconds"].get<double>(), 0.0);
    EXPECT_EQ(nlohmann::json::parse(run(standard_args() + " --seed 4 --json").out)["params"],
              j["params"]);
    EXPECT_NE(nlohmann::json::parse(run(standard_args() + " --seed 5 --json").out)["params"],
              j["params"]);
  }
}

TEST_F(ProposeCli, ReplaysTheHistoryLikeAnInProcessOptimizer) {
  // Driving an apparatus through the CLI, one call per evaluation, gives the same proposals as
  // the in-process optimizer with the same seed: the history is replayed ask by ask.
  ParamSpace space{{{"theta", 0.0, 6.283185307179586, true}, {"w", -1.0, 1.0, false}}};
  BayesOptions opt;
  opt.seed = 9;
  opt.n_initial = 3;
  opt.acquisition = AcquisitionChoice::kHedge;
  BayesOptimizer bo(space, opt);
  std::string csv = "w,theta,reward,note\n";  // columns in any order; extra columns ignored
  for (int k = 0; k < 7; ++k) {
    write("history.csv", csv);
    const testing::CommandResult r =
        run(standard_args() + " --seed 9 --n-initial 3 --acq hedge --json");
    ASSERT_EQ(r.status, 0) << r.err;
    const nlohmann::json j = nlohmann::json::parse(r.out);
    const Proposal p = bo.ask();
    ASSERT_EQ(j["params"][0].get<double>(), p.params[0]) << "step " << k;
    ASSERT_EQ(j["params"][1].get<double>(), p.params[1]) << "step " << k;
    EXPECT_EQ(j["acq"], p.acquisition);
    const double reward = std::cos(p.params[0]) - p.params[1] * p.params[1];
    bo.tell(p.params, reward);
    char row[200];
    std::snprintf(row, sizeof row, "%.17g,%.17g,%.17g,x\n", p.params[1], p.params[0], reward);
    csv += row;
  }
  const nlohmann::json last = nlohmann::json::parse(
      run(standard_args() + " --seed 9 --n-initial 3 --acq hedge --json").out);
  EXPECT_NE(last["acq"], "initial");
  EXPECT_TRUE(last["predicted_mean"].is_number());
  EXPECT_GT(last["predicted_std"].get<double>(), 0.0);
}

TEST_F(ProposeCli, PlainOutputNamesTheFields) {
  write("history.csv", "theta,w,reward\n0.5,0.1,1.0\n");
  const testing::CommandResult r = run(standard_args() + " --acq lcb --n-initial 0");
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("params: ["), std::string::npos);
  EXPECT_NE(r.out.find("acq: \"lcb\""), std::string::npos);
}

TEST_F(ProposeCli, BadInputIsOneLineAndExitStatusTwo) {
  write("history.csv", "theta,w,reward\n1.0,0.5,0.3\n");
  expect_usage_error("--space " + path("nope.json") + " --history " + path("history.csv"),
                     "nope.json: cannot read a parameter space");
  expect_usage_error(standard_args("nope.csv"), "nope.csv: cannot read a history");
  write("bad.json", "{\"dims\": [");
  expect_usage_error("--space " + path("bad.json") + " --history " + path("history.csv"),
                     "not valid JSON");
  write("bad.json", R"({"dims": [{"name": "theta", "low": 0, "high": 1e400}]})");
  expect_usage_error("--space " + path("bad.json") + " --history " + path("history.csv"),
                     "not valid JSON");
  write("bad.json", R"({"dims": [{"name": "theta", "low": 0}]})");
  expect_usage_error("--space " + path("bad.json") + " --history " + path("history.csv"),
                     "dims[0]: missing field 'high'");
  write("bad.json", R"({"dims": [{"name": "reward", "low": 0, "high": 1}]})");
  expect_usage_error("--space " + path("bad.json") + " --history " + path("history.csv"),
                     "'reward'");

  write("h.csv", "w,reward\n0.5,0.3\n");
  expect_usage_error(standard_args("h.csv"), "missing column 'theta'");
  write("h.csv", "theta,w,reward,theta\n1,0.5,0.3,2\n");
  expect_usage_error(standard_args("h.csv"), "column 'theta' appears more than once");
  write("h.csv", "theta,w,score\n1,0.5,0.3\n");
  expect_usage_error(standard_args("h.csv"), "missing column 'reward'");
  write("h.csv", "theta,w,reward\n1,0.5,0.3\n2,0.1,abc\n");
  expect_usage_error(standard_args("h.csv"), "line 3, column 'reward': 'abc' is not a number");
  write("h.csv", "theta,w,reward\nnan,0.5,0.3\n");
  expect_usage_error(standard_args("h.csv"), "line 2, column 'theta': nan is not a finite number");
  write("h.csv", "theta,w,reward\n1,0.5,inf\n");
  expect_usage_error(standard_args("h.csv"), "column 'reward': inf is not a finite number");
  write("h.csv", "theta,w,reward\n1,0.5\n");
  expect_usage_error(standard_args("h.csv"), "line 2: 2 cells");
  write("h.csv", "theta,w,reward\n1,1.5,0.2\n");
  expect_usage_error(standard_args("h.csv"), "line 2, column 'w': 1.5 is outside [-1, 1]");

  // A folder as the history had been read as an empty one (a random proposal, status 0), and a
  // FIFO hung for ever; a mistyped key silently made a dimension non-periodic.
  fs::create_directory(path("folder"));
  expect_usage_error(standard_args("folder"), "folder: a folder, not a history");
  ASSERT_EQ(::mkfifo(path("fifo").c_str(), 0600), 0);
  expect_usage_error(standard_args("fifo"), "fifo: not a regular file");
  expect_usage_error("--space " + path("fifo") + " --history " + path("history.csv"),
                     "not a regular file");
  write("bad.json", R"({"dims": [{"name": "theta", "low": 0, "high": 1, "perodic": true}]})");
  expect_usage_error("--space " + path("bad.json") + " --history " + path("history.csv"),
                     "dims[0]: unknown key 'perodic'");

  expect_usage_error(standard_args() + " --acq ucb", "--acq");
  expect_usage_error(standard_args() + " --n-initial -1", "--n-initial");
  expect_usage_error("--history " + path("history.csv"), "--space");
}

// Histories a lab kept by hand or in a spreadsheet, damaged: a proposal inside the space, or one
// line on stderr and status 2.
TEST_F(ProposeCli, DamagedHistoriesGiveAProposalOrOneLine) {
  const std::string good =
      "theta,w,reward\n1.0,0.5,0.3\n2.5,-0.25,0.1\n4.0,0.75,-0.2\n0.5,0.0,0.4\n5.5,-0.9,0.05\n";
  int proposed = 0;
  for (const std::string& text : testing::damaged_copies(good, 24, 71)) {
    write("damaged.csv", text);
    const testing::CommandResult r = run(standard_args("damaged.csv") + " --n-initial 2 --json");
    if (r.status == 0) {
      ++proposed;
      const nlohmann::json j = nlohmann::json::parse(r.out);
      const double theta = j.at("params").at(0), w = j.at("params").at(1);
      EXPECT_TRUE(theta >= 0 && theta < 2 * M_PI && w >= -1 && w <= 1) << text << r.out;
      continue;
    }
    EXPECT_EQ(r.status, 2) << text << r.err;
    EXPECT_TRUE(r.out.empty()) << text;
    EXPECT_EQ(std::count(r.err.begin(), r.err.end(), '\n'), 1) << text << r.err;
    const bool plain = std::none_of(r.err.begin(), r.err.end() - 1,
                                    [](char c) { return static_cast<unsigned char>(c) < 0x20; });
    EXPECT_TRUE(plain) << "a control byte on stderr: " << r.err;
  }
  EXPECT_GT(proposed, 0);  // a digit changed is still a history
}

TEST_F(ProposeCli, PeriodicHistoryValuesAreWrapped) {
  write("history.csv", "theta,w,reward\n7.0,0.5,0.3\n-1.0,0.0,0.1\n");
  const testing::CommandResult r = run(standard_args() + " --n-initial 0 --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const double theta = nlohmann::json::parse(r.out)["params"][0];
  EXPECT_TRUE(theta >= 0 && theta < 2 * M_PI);
}

// Excel writes a byte order mark before the header: it is not part of the first column's name.
TEST_F(ProposeCli, AByteOrderMarkBeforeTheHeaderIsSkipped) {
  write("plain.csv", "theta,w,reward\n1.0,0.5,0.3\n2.0,0.1,0.2\n");
  write("bom.csv", "\xEF\xBB\xBFtheta,w,reward\n1.0,0.5,0.3\n2.0,0.1,0.2\n");
  const testing::CommandResult plain = run(standard_args("plain.csv") + " --json");
  const testing::CommandResult bom = run(standard_args("bom.csv") + " --json");
  ASSERT_EQ(bom.status, 0) << bom.err;
  EXPECT_EQ(nlohmann::json::parse(bom.out)["params"], nlohmann::json::parse(plain.out)["params"]);
}

// A spreadsheet quotes its cells, and a column of notes may hold commas inside its quotes.
TEST_F(ProposeCli, QuotedCellsAndCommasInsideQuotesAreRead) {
  write("plain.csv", "theta,w,reward\n1.0,0.5,0.3\n2.0,0.1,0.2\n");
  write("quoted.csv",
        "\"theta\",\"w\",\"note\",\"reward\"\n\"1.0\",\"0.5\",\"tired, slow\",\"0.3\"\n"
        "2.0,0.1,\"said \"\"ok\"\"\",0.2\n");
  const testing::CommandResult plain = run(standard_args("plain.csv") + " --json");
  const testing::CommandResult quoted = run(standard_args("quoted.csv") + " --json");
  ASSERT_EQ(quoted.status, 0) << quoted.err;
  EXPECT_EQ(nlohmann::json::parse(quoted.out)["params"],
            nlohmann::json::parse(plain.out)["params"]);
}

}  // namespace
}  // namespace mimi
