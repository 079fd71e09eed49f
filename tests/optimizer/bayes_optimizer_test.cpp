#include "optimizer/bayes_optimizer.h"

#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <limits>
#include <map>
#include <numbers>
#include <random>

#include "optimizer/benchmark_problems.h"

namespace mimi {
namespace {

constexpr double kTwoPi = 2 * std::numbers::pi;

ParamSpace space_of(std::vector<ParamDim> dims) {
  return ParamSpace{std::move(dims)};
}

void expect_bo_beats_random(const BenchmarkProblem& p, int seeds, double max_bo_regret) {
  double bo = 0, rs = 0;
  for (int s = 0; s < seeds; ++s) {
    bo += simple_regret(p, true, s, 30) / seeds;
    rs += simple_regret(p, false, s, 30) / seeds;
  }
  std::printf("  mean simple regret after 30 evaluations over %d seeds: BO %.4f, random %.4f\n",
              seeds, bo, rs);
  EXPECT_LT(bo, 0.5 * rs);
  EXPECT_LT(bo, max_bo_regret);
}

TEST(BayesOptimizerRegret, AngleFunctionBeatsRandomSearch) {
  expect_bo_beats_random(angle_problem(), 8, 0.02);
}

TEST(BayesOptimizerRegret, BraninBeatsRandomSearch) {
  expect_bo_beats_random(branin_problem(), 5, 0.5);
}

TEST(BayesOptimizerRegret, EightDimensionsBeatsRandomSearch) {
  expect_bo_beats_random(eight_d_problem(), 3, 1.2);
}

double wrapped_distance(double a, double b) {
  const double d = std::fmod(std::abs(a - b), kTwoPi);
  return std::min(d, kTwoPi - d);
}

TEST(BayesOptimizer, PeriodicOptimumOnTheSeamIsFoundFromEitherSide) {
  const BenchmarkProblem p = angle_problem();
  for (const std::vector<double>& start :
       {std::vector<double>{0.8, 1.6, 2.4, 3.2}, std::vector<double>{5.5, 4.7, 3.9, 3.1}}) {
    BayesOptions opt;
    opt.n_initial = 0;
    opt.seed = 3;
    BayesOptimizer bo(p.space, opt);
    for (double theta : start)
      bo.tell(Eigen::VectorXd::Constant(1, theta), p.value(Eigen::VectorXd::Constant(1, theta)));
    for (int k = 0; k < 10; ++k) {
      const Eigen::VectorXd x = bo.ask().params;
      bo.tell(x, p.value(x));
    }
    EXPECT_LT(wrapped_distance(bo.best().params[0], 0.0), 0.05) << "starting at " << start[0];
  }
}

// --- ask / tell, state ---------------------------------------------------------------------

TEST(BayesOptimizer, InitialDesignIsSeededAndUniform) {
  const ParamSpace space = space_of({{"a", -2.0, 3.0, false}, {"b", 10.0, 11.0, true}});
  auto first_proposals = [&](std::uint64_t seed) {
    BayesOptions opt;
    opt.seed = seed;
    opt.n_initial = 4;
    BayesOptimizer bo(space, opt);
    std::vector<Eigen::VectorXd> xs;
    for (int k = 0; k < 4; ++k) {
      const Proposal p = bo.ask();
      EXPECT_EQ(p.acquisition, "initial");
      EXPECT_EQ(p.predicted_mean.has_value(), k > 0);
      EXPECT_TRUE(space.contains(p.params));
      xs.push_back(p.params);
      bo.tell(p.params, p.params.sum());
    }
    EXPECT_NE(bo.ask().acquisition, "initial");
    return xs;
  };
  const auto a = first_proposals(42), b = first_proposals(42), c = first_proposals(43);
  for (int k = 0; k < 4; ++k) {
    EXPECT_EQ(a[k], b[k]);
    EXPECT_NE(a[k], c[k]);
  }
  // Uniform: over many draws both coordinates fill their interval evenly.
  BayesOptions opt;
  opt.n_initial = 1000000;
  BayesOptimizer bo(space, opt);
  Eigen::VectorXd mean = Eigen::VectorXd::Zero(2);
  for (int k = 0; k < 2000; ++k) mean += space.to_unit(bo.ask().params) / 2000.0;
  EXPECT_NEAR(mean[0], 0.5, 0.03);
  EXPECT_NEAR(mean[1], 0.5, 0.03);
}

// Runs `steps` ask/tell rounds on a deterministic function.
void run(BayesOptimizer& bo, int steps, std::vector<Proposal>* out = nullptr) {
  for (int k = 0; k < steps; ++k) {
    const Proposal p = bo.ask();
    bo.tell(p.params,
            std::cos(p.params[0]) + 0.3 * std::sin(3 * p.params[1]) - p.params[1] * p.params[1]);
    if (out) out->push_back(p);
  }
}

TEST(BayesOptimizer, RestoredStateProposesExactlyWhatTheUninterruptedOneWould) {
  const ParamSpace space = space_of({{"theta", 0.0, kTwoPi, true}, {"w", -1.0, 1.0, false}});
  for (AcquisitionChoice acq : {AcquisitionChoice::kRandom, AcquisitionChoice::kHedge,
                                AcquisitionChoice::kEI, AcquisitionChoice::kLCB}) {
    for (int split : {2, 7}) {  // inside the initial design, and after it
      BayesOptions opt;
      opt.acquisition = acq;
      opt.n_initial = 4;
      opt.seed = 17;
      BayesOptimizer original(space, opt);
      run(original, split);
      const std::string saved = original.to_json().dump();
      BayesOptimizer restored = BayesOptimizer::from_json(nlohmann::json::parse(saved));
      EXPECT_EQ(restored.to_json().dump(), saved);

      std::vector<Proposal> a, b;
      run(original, 4, &a);
      run(restored, 4, &b);
      for (int k = 0; k < 4; ++k) {
        EXPECT_EQ(a[k].params, b[k].params) << acquisition_choice_name(acq) << " split " << split;
        EXPECT_EQ(a[k].acquisition, b[k].acquisition);
        EXPECT_EQ(a[k].predicted_mean, b[k].predicted_mean);
        EXPECT_EQ(a[k].predicted_std, b[k].predicted_std);
      }
      EXPECT_EQ(original.to_json().dump(), restored.to_json().dump());
    }
  }
}

TEST(BayesOptimizer, StateErrorsNameTheField) {
  BayesOptimizer bo(space_of({{"a", 0.0, 1.0, false}}), {});
  run(bo, 0);
  nlohmann::json s = bo.to_json();
  s["observations"] = {{{"params", {0.5}}}};
  try {
    BayesOptimizer::from_json(s);
    FAIL() << "accepted an observation without a reward";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("observations[0].reward"), std::string::npos) << e.what();
  }
  s = bo.to_json();
  s["rng"] = "not a generator";
  EXPECT_THROW(BayesOptimizer::from_json(s), std::invalid_argument);
  s = bo.to_json();
  s["options"]["acquisition"] = "ucb";
  EXPECT_THROW(BayesOptimizer::from_json(s), std::invalid_argument);
  s = bo.to_json();
  s.erase("hedge");
  EXPECT_THROW(BayesOptimizer::from_json(s), std::invalid_argument);
}

TEST(BayesOptimizer, AcquisitionChoices) {
  const ParamSpace space = space_of({{"theta", 0.0, kTwoPi, true}, {"w", -1.0, 1.0, false}});
  std::map<std::string, int> used;
  BayesOptions opt;
  opt.n_initial = 3;
  BayesOptimizer bo(space, opt);
  std::vector<Proposal> ps;
  run(bo, 25, &ps);
  for (const Proposal& p : ps) ++used[p.acquisition];
  EXPECT_EQ(used["initial"], 3);
  EXPECT_GT(used["ei"], 0);
  EXPECT_GT(used["pi"], 0);
  EXPECT_GT(used["lcb"], 0);

  opt.acquisition = AcquisitionChoice::kPI;
  BayesOptimizer pi(space, opt);
  ps.clear();
  run(pi, 6, &ps);
  for (int k = 3; k < 6; ++k) EXPECT_EQ(ps[k].acquisition, "pi");

  opt.acquisition = AcquisitionChoice::kHedge;
  BayesOptimizer hedge(space, opt);
  run(hedge, 8);
  const nlohmann::json s = hedge.to_json();
  EXPECT_EQ(s["hedge"]["pending"].size(), 3u);
  EXPECT_NE(s["hedge"]["gains"][0].get<double>(), 0.0);  // gains are updated from the refitted GP

  EXPECT_EQ(parse_acquisition_choice("hedge"), AcquisitionChoice::kHedge);
  EXPECT_THROW(parse_acquisition_choice("gp_hedge"), std::invalid_argument);
}

// --- robustness ------------------------------------------------------------------------------

void expect_valid(const ParamSpace& space, const Proposal& p) {
  ASSERT_EQ(p.params.size(), space.size());
  EXPECT_TRUE(p.params.allFinite());
  EXPECT_TRUE(space.contains(p.params)) << p.params.transpose();
  if (p.predicted_mean) {
    EXPECT_TRUE(std::isfinite(*p.predicted_mean));
    EXPECT_TRUE(std::isfinite(*p.predicted_std) && *p.predicted_std >= 0);
  }
}

TEST(BayesOptimizerRobustness, NonFiniteObservationsAreRefused) {
  BayesOptimizer bo(space_of({{"a", 0.0, 1.0, false}, {"t", 0.0, 1.0, true}}), {});
  const Eigen::Vector2d x(0.5, 0.5);
  EXPECT_THROW(bo.tell(x, std::numeric_limits<double>::quiet_NaN()), std::invalid_argument);
  EXPECT_THROW(bo.tell(x, std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(bo.tell(x, -std::numeric_limits<double>::infinity()), std::invalid_argument);
  EXPECT_THROW(bo.tell(Eigen::Vector2d(std::nan(""), 0.5), 1.0), std::invalid_argument);
  EXPECT_THROW(bo.tell(Eigen::Vector2d(1.5, 0.5), 1.0), std::invalid_argument);  // out of bounds
  EXPECT_THROW(bo.tell(Eigen::VectorXd::Zero(3), 1.0), std::invalid_argument);   // wrong size
  EXPECT_TRUE(bo.observations().empty());
  bo.tell(Eigen::Vector2d(0.5, 1.25), 1.0);  // a periodic coordinate is wrapped
  EXPECT_DOUBLE_EQ(bo.observations()[0].params[1], 0.25);
}

TEST(BayesOptimizerRobustness, DuplicatePoints) {
  const ParamSpace space = space_of({{"a", 0.0, 1.0, false}, {"b", -3.0, 3.0, false}});
  BayesOptions opt;
  opt.n_initial = 0;
  BayesOptimizer bo(space, opt);
  for (int k = 0; k < 6; ++k)
    bo.tell(Eigen::Vector2d(0.3, 1.0), 0.1 * k);  // same point, different rewards
  bo.tell(Eigen::Vector2d(0.7, -2.0), -1.0);
  bo.tell(Eigen::Vector2d(0.7, -2.0), -1.0);
  for (int k = 0; k < 3; ++k) {
    const Proposal p = bo.ask();
    expect_valid(space, p);
    bo.tell(p.params, 0.0);
  }
}

TEST(BayesOptimizerRobustness, ConstantObjective) {
  const ParamSpace space = space_of({{"a", 0.0, 1.0, false}, {"t", 0.0, kTwoPi, true}});
  BayesOptions opt;
  opt.n_initial = 3;
  BayesOptimizer bo(space, opt);
  for (int k = 0; k < 10; ++k) {
    const Proposal p = bo.ask();
    expect_valid(space, p);
    if (p.predicted_mean) {
      EXPECT_NEAR(*p.predicted_mean, 3.0, 1e-6);
    }
    bo.tell(p.params, 3.0);
  }
}

TEST(BayesOptimizerRobustness, SingleObservation) {
  const ParamSpace space = space_of({{"a", 0.0, 1.0, false}});
  for (AcquisitionChoice acq : {AcquisitionChoice::kEI, AcquisitionChoice::kPI,
                                AcquisitionChoice::kLCB, AcquisitionChoice::kHedge}) {
    BayesOptions opt;
    opt.n_initial = 1;
    opt.acquisition = acq;
    BayesOptimizer bo(space, opt);
    bo.tell(Eigen::VectorXd::Constant(1, 0.4), 2.5);
    const Proposal p = bo.ask();
    EXPECT_NE(p.acquisition, "initial");
    expect_valid(space, p);
  }
}

TEST(BayesOptimizerRobustness, IllConditionedKernel) {
  // Clusters of points 1e-12 apart with different rewards, and a tiny box.
  const ParamSpace space = space_of({{"a", 1e6, 1e6 + 1e-3, false}, {"t", -1e-3, 1e-3, true}});
  BayesOptions opt;
  opt.n_initial = 0;
  BayesOptimizer bo(space, opt);
  for (int k = 0; k < 12; ++k)
    bo.tell(space.from_unit(Eigen::Vector2d(0.5 + 1e-12 * k, 0.25 - 1e-12 * k)), std::sin(k));
  for (int k = 0; k < 12; ++k)
    bo.tell(space.from_unit(Eigen::Vector2d(0.1 * (k % 3), 0.9)), 1e-9 * k);
  for (int k = 0; k < 4; ++k) {
    const Proposal p = bo.ask();
    expect_valid(space, p);
    bo.tell(p.params, 0.5);
  }
}

TEST(BayesOptimizerRobustness, ProposalsStayInsideTheBounds) {
  const std::vector<ParamSpace> spaces = {
      space_of({{"a", -1e9, 1e9, false}}),
      space_of({{"a", 0.0, 1.0, false}, {"t", -kTwoPi, 0.0, true}, {"b", 5.0, 5.5, false}}),
      space_of({{"t", 0.0, 1.0, true}, {"u", 0.0, 1.0, true}}),
  };
  for (const ParamSpace& space : spaces) {
    BayesOptions opt;
    opt.n_initial = 2;
    opt.acquisition = AcquisitionChoice::kLCB;  // LCB likes the corners: the hardest case
    BayesOptimizer bo(space, opt);
    for (int k = 0; k < 12; ++k) {
      const Proposal p = bo.ask();
      expect_valid(space, p);
      // Rewards that grow without bound towards a corner push proposals onto the bounds.
      bo.tell(p.params, space.to_unit(p.params).sum() * 1e3);
    }
  }
}

TEST(BayesOptimizer, PosteriorInterpolatesObservationsWithoutChangingProposals) {
  const ParamSpace space = space_of({{"theta", 0.0, kTwoPi, true}});
  BayesOptions o;
  o.n_initial = 2;
  o.seed = 3;
  BayesOptimizer opt(space, o), twin(space, o);
  for (double theta : {0.5, 2.0, 4.0}) {
    opt.tell(Eigen::VectorXd::Constant(1, theta), std::cos(theta));
    twin.tell(Eigen::VectorXd::Constant(1, theta), std::cos(theta));
  }
  opt.ask();
  twin.ask();
  const GaussianProcess gp = opt.posterior();
  for (double theta : {0.5, 2.0, 4.0}) {
    const GpPrediction p = gp.predict(space.to_unit(Eigen::VectorXd::Constant(1, theta)));
    EXPECT_NEAR(p.mean, std::cos(theta), 0.15) << theta;
  }
  // Reading the posterior leaves the optimizer's next proposal as it was.
  EXPECT_TRUE(opt.ask().params.isApprox(twin.ask().params));
  EXPECT_THROW(BayesOptimizer(space, o).posterior(), std::logic_error);
}

}  // namespace
}  // namespace mimi
