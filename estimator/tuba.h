// The TUBA lower bound on I(x; (s, s')) (Poole et al. 2019, as in DESIGN.md), per example j:
//   bound_j = T(x_j, s_j, s'_j) - ( mean_k exp(T(x_k', s_j, s'_j) - a(s_j, s'_j)) + a_j - 1 )
// with K negatives x_k'. exp(T) and exp(a) are never formed apart: only exp(T - a), and that
// as exp(max) * mean exp(d - max) in double, so large T or a cannot overflow on their own.
#pragma once

#include <Eigen/Core>

namespace mimi {

// t_pos: 1 x m, T on the positive pairs. t_neg: m x K, row j holds T on example j's negatives.
// a: 1 x m. Returns the sum over the m examples of bound_j (non-finite if the fit diverged).
double tuba_bound_sum(const Eigen::Ref<const Eigen::RowVectorXf>& t_pos,
                      const Eigen::Ref<const Eigen::MatrixXf>& t_neg,
                      const Eigen::Ref<const Eigen::RowVectorXf>& a);

// Same value, plus the gradients of the loss  L = -scale * sum_j bound_j  (scale = 1 / batch size
// gives the negated mean bound that training minimises):
//   dL/dt_pos_j = -scale, dL/dt_neg_jk = scale * exp(t_neg_jk - a_j) / K,
//   dL/da_j = scale * (1 - mean_k exp(t_neg_jk - a_j)).
double tuba_bound_sum_and_grad(const Eigen::Ref<const Eigen::RowVectorXf>& t_pos,
                               const Eigen::Ref<const Eigen::MatrixXf>& t_neg,
                               const Eigen::Ref<const Eigen::RowVectorXf>& a, float scale,
                               Eigen::Ref<Eigen::RowVectorXf> dt_pos,
                               Eigen::Ref<Eigen::MatrixXf> dt_neg,
                               Eigen::Ref<Eigen::RowVectorXf> da);

}  // namespace mimi
