#include "estimator/tuba.h"

#include <cmath>

namespace mimi {

namespace {
// mean_k exp(d_k) for d_k = t_neg(j, k) - a_j, and the shift (max_k d_k) it was computed with.
struct ShiftedMean {
  double shift;
  double sum_shifted;  // sum_k exp(d_k - shift), in [1, K]
  double mean;         // exp(shift) * sum_shifted / K
};

ShiftedMean shifted_mean_exp(const Eigen::Ref<const Eigen::MatrixXf>& t_neg, long j, double a_j) {
  const auto d = t_neg.row(j).cast<double>().array() - a_j;
  ShiftedMean r;
  r.shift = d.maxCoeff();
  r.sum_shifted = (d - r.shift).exp().sum();
  r.mean = std::exp(r.shift) * r.sum_shifted / static_cast<double>(t_neg.cols());
  return r;
}
}  // namespace

double tuba_bound_sum(const Eigen::Ref<const Eigen::RowVectorXf>& t_pos,
                      const Eigen::Ref<const Eigen::MatrixXf>& t_neg,
                      const Eigen::Ref<const Eigen::RowVectorXf>& a) {
  double sum = 0.0;
  for (long j = 0; j < t_pos.size(); ++j) {
    const double a_j = a[j];
    sum += double(t_pos[j]) - (shifted_mean_exp(t_neg, j, a_j).mean + a_j - 1.0);
  }
  return sum;
}

double tuba_bound_sum_and_grad(const Eigen::Ref<const Eigen::RowVectorXf>& t_pos,
                               const Eigen::Ref<const Eigen::MatrixXf>& t_neg,
                               const Eigen::Ref<const Eigen::RowVectorXf>& a, float scale,
                               Eigen::Ref<Eigen::RowVectorXf> dt_pos,
                               Eigen::Ref<Eigen::MatrixXf> dt_neg,
                               Eigen::Ref<Eigen::RowVectorXf> da) {
  double sum = 0.0;
  for (long j = 0; j < t_pos.size(); ++j) {
    const double a_j = a[j];
    const ShiftedMean e = shifted_mean_exp(t_neg, j, a_j);
    sum += double(t_pos[j]) - (e.mean + a_j - 1.0);
    // scale * exp(d_k) / K = scale * mean * exp(d_k - shift) / sum_shifted: no overflow unless
    // the mean itself does.
    const double w = scale * e.mean / e.sum_shifted;
    dt_neg.row(j) =
        ((t_neg.row(j).cast<double>().array() - (a_j + e.shift)).exp() * w).cast<float>();
    dt_pos[j] = -scale;
    da[j] = static_cast<float>(scale * (1.0 - e.mean));
  }
  return sum;
}

}  // namespace mimi
