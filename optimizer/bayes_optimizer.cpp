#include "optimizer/bayes_optimizer.h"

#include <algorithm>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mimi {

namespace {

constexpr AcquisitionKind kKinds[3] = {AcquisitionKind::kExpectedImprovement,
                                       AcquisitionKind::kProbabilityOfImprovement,
                                       AcquisitionKind::kLowerConfidenceBound};

// Where the first likelihood maximisation starts: a length scale of half the box, unit amplitude
// (the targets are normalised) and a little noise.
MaternKernel default_kernel(const ParamSpace& space) {
  MaternKernel k;
  k.length_scales = Eigen::VectorXd::Constant(space.size(), 0.5);
  k.amplitude = 1.0;
  k.noise = 1e-2;
  for (const ParamDim& d : space.dims) k.periodic.push_back(d.periodic);
  return k;
}

Eigen::VectorXd uniform_point(int d, std::mt19937_64& rng) {
  Eigen::VectorXd u(d);
  for (int i = 0; i < d; ++i) u[i] = uniform01(rng);
  return u;
}

std::string rng_to_string(const std::mt19937_64& rng) {
  std::ostringstream out;
  out << rng;
  return out.str();
}

// JSON reading with errors that name the field.
const nlohmann::json& field(const nlohmann::json& j, const std::string& key,
                            const std::string& at) {
  if (!j.is_object() || !j.contains(key))
    throw std::invalid_argument("optimizer state: missing field '" + at + key + "'");
  return j.at(key);
}

double number(const nlohmann::json& j, const std::string& key, const std::string& at) {
  const nlohmann::json& v = field(j, key, at);
  if (!v.is_number())
    throw std::invalid_argument("optimizer state: '" + at + key + "' must be a number");
  return v.get<double>();
}

Eigen::VectorXd vector(const nlohmann::json& v, int size, const std::string& name) {
  if (!v.is_array() || static_cast<int>(v.size()) != size)
    throw std::invalid_argument("optimizer state: '" + name + "' must be an array of " +
                                std::to_string(size) + " numbers");
  Eigen::VectorXd out(size);
  for (int i = 0; i < size; ++i) {
    if (!v[i].is_number())
      throw std::invalid_argument("optimizer state: '" + name + "' must hold numbers");
    out[i] = v[i].get<double>();
  }
  return out;
}

nlohmann::json to_array(const Eigen::VectorXd& v) {
  return std::vector<double>(v.begin(), v.end());
}

}  // namespace

const char* acquisition_choice_name(AcquisitionChoice choice) {
  switch (choice) {
    case AcquisitionChoice::kRandom:
      return "random";
    case AcquisitionChoice::kEI:
      return "ei";
    case AcquisitionChoice::kPI:
      return "pi";
    case AcquisitionChoice::kLCB:
      return "lcb";
    case AcquisitionChoice::kHedge:
      return "hedge";
  }
  return "?";
}

AcquisitionChoice parse_acquisition_choice(const std::string& name) {
  for (AcquisitionChoice c :
       {AcquisitionChoice::kRandom, AcquisitionChoice::kEI, AcquisitionChoice::kPI,
        AcquisitionChoice::kLCB, AcquisitionChoice::kHedge})
    if (name == acquisition_choice_name(c)) return c;
  throw std::invalid_argument("unknown acquisition '" + name + "' (random, ei, pi, lcb or hedge)");
}

BayesOptimizer::BayesOptimizer(ParamSpace space, BayesOptions options)
    : space_(std::move(space)), options_(options), rng_(options.seed) {
  space_.validate();
  if (options_.n_initial < 0) throw std::invalid_argument("n_initial must be >= 0");
  if (options_.n_candidates < 0 || options_.n_local < 0 || options_.gp_restarts < 0)
    throw std::invalid_argument("optimizer: candidate, local and restart counts must be >= 0");
  if (!std::isfinite(options_.acq.xi) || !std::isfinite(options_.acq.kappa) ||
      !std::isfinite(options_.hedge_eta))
    throw std::invalid_argument("optimizer: xi, kappa and hedge_eta must be finite");
}

const Observation& BayesOptimizer::best() const {
  if (observations_.empty()) throw std::logic_error("optimizer: no observation yet");
  return *std::max_element(
      observations_.begin(), observations_.end(),
      [](const Observation& a, const Observation& b) { return a.reward < b.reward; });
}

void BayesOptimizer::tell(const Eigen::VectorXd& params, double reward) {
  if (params.size() != space_.size())
    throw std::invalid_argument("tell: expected " + std::to_string(space_.size()) +
                                " parameters, got " + std::to_string(params.size()));
  if (!std::isfinite(reward))
    throw std::invalid_argument("tell: the reward must be finite (got " + std::to_string(reward) +
                                ")");
  for (int i = 0; i < space_.size(); ++i) {
    const ParamDim& d = space_.dims[i];
    if (!std::isfinite(params[i]))
      throw std::invalid_argument("tell: parameter '" + d.name + "' is not finite");
    if (!d.periodic && (params[i] < d.low || params[i] > d.high))
      throw std::invalid_argument("tell: parameter '" + d.name +
                                  "' = " + std::to_string(params[i]) + " is outside [" +
                                  std::to_string(d.low) + ", " + std::to_string(d.high) + "]");
  }
  // An in-range point is stored as given, so a restored state holds the very same doubles.
  observations_.push_back({space_.contains(params) ? params : space_.canonical(params), reward});
}

void BayesOptimizer::observation_matrix(Eigen::MatrixXd& X, Eigen::VectorXd& y) const {
  const int n = static_cast<int>(observations_.size());
  X.resize(space_.size(), n);
  y.resize(n);
  for (int k = 0; k < n; ++k) {
    X.col(k) = space_.to_unit(observations_[k].params);
    y[k] = observations_[k].reward;
  }
}

GaussianProcess BayesOptimizer::fit_gp() {
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  observation_matrix(X, y);
  GaussianProcess gp;
  gp.fit_optimized(X, y, kernel_ ? *kernel_ : default_kernel(space_), options_.gp_restarts, rng_);
  kernel_ = gp.kernel();
  return gp;
}

GaussianProcess BayesOptimizer::posterior() const {
  if (observations_.empty())
    throw std::logic_error("BayesOptimizer::posterior without observations");
  Eigen::MatrixXd X;
  Eigen::VectorXd y;
  observation_matrix(X, y);
  GaussianProcess gp;
  gp.fit(X, y, kernel_ ? *kernel_ : default_kernel(space_));
  return gp;
}

Proposal BayesOptimizer::ask() {
  Proposal p;
  if (observations_.empty() || static_cast<int>(observations_.size()) < options_.n_initial) {
    p.params = space_.from_unit(uniform_point(space_.size(), rng_));
    p.acquisition = "initial";
    if (!observations_.empty()) {
      const GpPrediction pred = fit_gp().predict(space_.to_unit(p.params));
      p.predicted_mean = pred.mean;
      p.predicted_std = pred.std;
    }
    return p;
  }
  return propose_with_gp(fit_gp());
}

Proposal BayesOptimizer::propose_with_gp(const GaussianProcess& gp) {
  const int d = space_.size();
  const AcquisitionSearch search{options_.n_candidates > 0 ? options_.n_candidates : 250 * (d + 1),
                                 options_.n_local};
  Proposal p;
  Eigen::VectorXd u;
  if (options_.acquisition == AcquisitionChoice::kHedge) {
    // skopt's gp_hedge: each acquisition nominates its maximiser; one is picked with probability
    // softmax(eta * gains); a nominee's gain grows by the reward the refitted GP predicts there
    // (skopt subtracts the predicted -reward).
    if (hedge_pending_.size() == 3)
      for (int k = 0; k < 3; ++k) hedge_gains_[k] += gp.predict(hedge_pending_[k]).mean;
    hedge_pending_.clear();
    for (AcquisitionKind kind : kKinds)
      hedge_pending_.push_back(maximize_acquisition(kind, gp, options_.acq, search, rng_).u);
    const double top = *std::max_element(hedge_gains_.begin(), hedge_gains_.end());
    std::array<double, 3> w{};
    for (int k = 0; k < 3; ++k) w[k] = std::exp(options_.hedge_eta * (hedge_gains_[k] - top));
    double r = uniform01(rng_) * (w[0] + w[1] + w[2]);
    int pick = 0;
    while (pick < 2 && r >= w[pick]) r -= w[pick++];
    u = hedge_pending_[pick];
    p.acquisition = acquisition_name(kKinds[pick]);
  } else {
    AcquisitionKind kind = kKinds[0];
    switch (options_.acquisition) {
      case AcquisitionChoice::kRandom:
        kind = kKinds[rng_() % 3];
        break;
      case AcquisitionChoice::kPI:
        kind = AcquisitionKind::kProbabilityOfImprovement;
        break;
      case AcquisitionChoice::kLCB:
        kind = AcquisitionKind::kLowerConfidenceBound;
        break;
      default:
        break;
    }
    u = maximize_acquisition(kind, gp, options_.acq, search, rng_).u;
    p.acquisition = acquisition_name(kind);
  }
  p.params = space_.from_unit(u);
  if (!space_.contains(p.params))
    p.params = space_.from_unit(uniform_point(d, rng_));  // last resort
  const GpPrediction pred = gp.predict(space_.to_unit(p.params));
  p.predicted_mean = pred.mean;
  p.predicted_std = pred.std;
  return p;
}

nlohmann::json BayesOptimizer::to_json() const {
  nlohmann::json obs = nlohmann::json::array();
  for (const Observation& o : observations_)
    obs.push_back({{"params", to_array(o.params)}, {"reward", o.reward}});
  nlohmann::json hyper = nullptr;
  if (kernel_)
    hyper = {{"length_scales", to_array(kernel_->length_scales)},
             {"amplitude", kernel_->amplitude},
             {"noise", kernel_->noise}};
  nlohmann::json pending = nlohmann::json::array();
  for (const Eigen::VectorXd& u : hedge_pending_) pending.push_back(to_array(u));
  return {
      {"format", "mimi-bayes-optimizer"},
      {"version", 1},
      {"space", param_space_to_json(space_)},
      {"options",
       {{"acquisition", acquisition_choice_name(options_.acquisition)},
        {"n_initial", options_.n_initial},
        {"seed", options_.seed},
        {"xi", options_.acq.xi},
        {"kappa", options_.acq.kappa},
        {"n_candidates", options_.n_candidates},
        {"n_local", options_.n_local},
        {"gp_restarts", options_.gp_restarts},
        {"hedge_eta", options_.hedge_eta}}},
      {"observations", obs},
      {"hyperparameters", hyper},
      {"rng", rng_to_string(rng_)},
      {"hedge", {{"gains", hedge_gains_}, {"pending", pending}}},
  };
}

BayesOptimizer BayesOptimizer::from_json(const nlohmann::json& state) {
  if (!state.is_object() || state.value("format", "") != "mimi-bayes-optimizer")
    throw std::invalid_argument("optimizer state: 'format' must be \"mimi-bayes-optimizer\"");
  if (number(state, "version", "") != 1)
    throw std::invalid_argument("optimizer state: unsupported 'version'");
  ParamSpace space;
  try {
    space = param_space_from_json(field(state, "space", ""));
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(std::string("optimizer state: space: ") + e.what());
  }
  const nlohmann::json& o = field(state, "options", "");
  BayesOptions opt;
  const nlohmann::json& acq = field(o, "acquisition", "options.");
  if (!acq.is_string())
    throw std::invalid_argument("optimizer state: 'options.acquisition' must be a string");
  opt.acquisition = parse_acquisition_choice(acq.get<std::string>());
  auto integer = [&](const char* key) {
    const nlohmann::json& v = field(o, key, "options.");
    if (!v.is_number_integer())
      throw std::invalid_argument(std::string("optimizer state: 'options.") + key +
                                  "' must be an integer");
    return v;
  };
  opt.n_initial = integer("n_initial").get<int>();
  opt.seed = integer("seed").get<std::uint64_t>();
  opt.n_candidates = integer("n_candidates").get<int>();
  opt.n_local = integer("n_local").get<int>();
  opt.gp_restarts = integer("gp_restarts").get<int>();
  opt.acq.xi = number(o, "xi", "options.");
  opt.acq.kappa = number(o, "kappa", "options.");
  opt.hedge_eta = number(o, "hedge_eta", "options.");
  BayesOptimizer bo(space, opt);

  const nlohmann::json& obs = field(state, "observations", "");
  if (!obs.is_array())
    throw std::invalid_argument("optimizer state: 'observations' must be an array");
  for (std::size_t k = 0; k < obs.size(); ++k) {
    const std::string at = "observations[" + std::to_string(k) + "].";
    bo.tell(vector(field(obs[k], "params", at), space.size(), at + "params"),
            number(obs[k], "reward", at));
  }
  const nlohmann::json& hyper = field(state, "hyperparameters", "");
  if (!hyper.is_null()) {
    MaternKernel k = default_kernel(space);
    k.length_scales = vector(field(hyper, "length_scales", "hyperparameters."), space.size(),
                             "hyperparameters.length_scales");
    k.amplitude = number(hyper, "amplitude", "hyperparameters.");
    k.noise = number(hyper, "noise", "hyperparameters.");
    if (!(k.length_scales.array() > 0).all() || !(k.amplitude > 0) || !(k.noise > 0))
      throw std::invalid_argument("optimizer state: hyperparameters must be positive");
    bo.kernel_ = k;
  }
  const nlohmann::json& rng = field(state, "rng", "");
  std::istringstream in(rng.is_string() ? rng.get<std::string>() : std::string());
  in >> bo.rng_;
  if (!rng.is_string() || in.fail())
    throw std::invalid_argument("optimizer state: 'rng' is not a generator state");
  const nlohmann::json& hedge = field(state, "hedge", "");
  const Eigen::VectorXd gains = vector(field(hedge, "gains", "hedge."), 3, "hedge.gains");
  for (int k = 0; k < 3; ++k) bo.hedge_gains_[k] = gains[k];
  const nlohmann::json& pending = field(hedge, "pending", "hedge.");
  if (!pending.is_array() || (pending.size() != 0 && pending.size() != 3))
    throw std::invalid_argument("optimizer state: 'hedge.pending' must hold 0 or 3 points");
  for (const nlohmann::json& u : pending)
    bo.hedge_pending_.push_back(vector(u, space.size(), "hedge.pending"));
  return bo;
}

}  // namespace mimi
