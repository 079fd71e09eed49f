#include "estimator/transition_dataset.h"

#include <charconv>
#include <cmath>
#include <numeric>
#include <stdexcept>

namespace mimi {

Delta parse_delta(const std::string& text) {
  if (text == "end") return Delta::end();
  int value = 0;
  const char* last = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), last, value);
  if (text.empty() || ec != std::errc() || ptr != last || value < 1)
    throw std::invalid_argument("delta must be a positive integer or 'end', got '" + text + "'");
  return {value, false};
}

std::string to_string(Delta d) {
  return d.to_end ? "end" : std::to_string(d.steps);
}

TransitionSet build_transitions(const std::vector<EpisodeData>& episodes, Delta delta) {
  if (episodes.empty()) throw std::invalid_argument("no episodes to build transitions from");
  const long dx = episodes[0].commands.cols(), ds = episodes[0].states.cols();
  if (dx < 1 || ds < 1)
    throw std::invalid_argument("episodes need at least one command and one state feature");
  long n = 0;
  for (size_t e = 0; e < episodes.size(); ++e) {
    const EpisodeData& ep = episodes[e];
    const std::string where =
        "episode " + std::to_string(e + 1) + " of " + std::to_string(episodes.size());
    if (ep.commands.cols() != dx || ep.states.cols() != ds)
      throw std::invalid_argument(where + ": feature counts differ from episode 1");
    if (ep.states.rows() != ep.commands.rows() + 1)
      throw std::invalid_argument(where + ": " + std::to_string(ep.commands.rows()) +
                                  " commands need " + std::to_string(ep.commands.rows() + 1) +
                                  " states (the last one final), got " +
                                  std::to_string(ep.states.rows()));
    for (long t = 0; t < ep.commands.rows(); ++t)
      if (!ep.commands.row(t).allFinite())
        throw std::invalid_argument(where + ", step " + std::to_string(t) +
                                    ": command is NaN or Inf");
    for (long t = 0; t < ep.states.rows(); ++t)
      if (!ep.states.row(t).allFinite())
        throw std::invalid_argument(where + ", step " + std::to_string(t) +
                                    ": state is NaN or Inf");
    const long steps = ep.commands.rows();
    n += delta.to_end ? steps : std::max(0L, steps - delta.steps + 1);
  }

  TransitionSet out;
  out.x.resize(dx, n);
  out.s.resize(ds, n);
  out.s_next.resize(ds, n);
  long i = 0;
  for (const EpisodeData& ep : episodes) {
    const long steps = ep.commands.rows();
    const long count = delta.to_end ? steps : std::max(0L, steps - delta.steps + 1);
    for (long t = 0; t < count; ++t, ++i) {
      out.x.col(i) = ep.commands.row(t).transpose();
      out.s.col(i) = ep.states.row(t).transpose();
      out.s_next.col(i) = ep.states.row(delta.to_end ? steps : t + delta.steps).transpose();
    }
  }
  return out;
}

void check_finite(const TransitionSet& data) {
  for (long i = 0; i < data.size(); ++i)
    if (!data.x.col(i).allFinite() || !data.s.col(i).allFinite() || !data.s_next.col(i).allFinite())
      throw std::invalid_argument("transition " + std::to_string(i) + " holds NaN or Inf");
}

Standardizer fit_standardizer(const Eigen::MatrixXf& f) {
  // Statistics in double: a float sum over thousands of samples loses digits.
  const Eigen::MatrixXd d = f.cast<double>();
  const Eigen::VectorXd mean = d.rowwise().mean();
  const Eigen::VectorXd var = (d.colwise() - mean).array().square().rowwise().mean();
  Standardizer st;
  st.mean = mean.cast<float>();
  st.inv_std = (var.array() > 1e-12).select(var.array().rsqrt(), 1.0).cast<float>();
  return st;
}

void apply_standardizer(const Standardizer& st, Eigen::MatrixXf& f) {
  f = (f.colwise() - st.mean).array().colwise() * st.inv_std.array();
}

long validation_size(long n, double train_fraction) {
  return n - static_cast<long>(std::floor(train_fraction * static_cast<double>(n)));
}

SplitSets split_and_standardize(const TransitionSet& data, double train_fraction, long min_val,
                                std::mt19937_64& rng) {
  const long n = data.size();
  const long n_val = validation_size(n, train_fraction);
  const long n_train = n - n_val;
  if (n_val < min_val || n_train < 2)
    throw std::invalid_argument("too few samples: " + std::to_string(n) + " transitions give " +
                                std::to_string(n_train) + " for training and " +
                                std::to_string(n_val) + " for validation; at least " +
                                std::to_string(min_val) + " validation samples are needed");
  std::vector<int> order(static_cast<size_t>(n));
  std::iota(order.begin(), order.end(), 0);
  shuffle_in_place(order, rng);
  const std::vector<int> train_idx(order.begin(), order.begin() + n_train);
  const std::vector<int> val_idx(order.begin() + n_train, order.end());

  SplitSets out;
  out.train = {data.x(Eigen::all, train_idx), data.s(Eigen::all, train_idx),
               data.s_next(Eigen::all, train_idx)};
  out.val = {data.x(Eigen::all, val_idx), data.s(Eigen::all, val_idx),
             data.s_next(Eigen::all, val_idx)};
  for (auto member : {&TransitionSet::x, &TransitionSet::s, &TransitionSet::s_next}) {
    const Standardizer st = fit_standardizer(out.train.*member);
    apply_standardizer(st, out.train.*member);
    apply_standardizer(st, out.val.*member);
  }
  return out;
}

}  // namespace mimi
