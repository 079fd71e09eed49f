#include "estimator/adam.h"

#include <cmath>

namespace mimi {

Adam make_adam(const AdamConfig& config, long num_params) {
  Adam a;
  a.config = config;
  a.m = Eigen::VectorXf::Zero(num_params);
  a.v = Eigen::VectorXf::Zero(num_params);
  return a;
}

void adam_step(Adam& a, Eigen::VectorXf& params, const Eigen::VectorXf& grad) {
  const AdamConfig& c = a.config;
  a.t += 1;
  a.m = c.beta1 * a.m + (1.0f - c.beta1) * grad;
  a.v = c.beta2 * a.v + (1.0f - c.beta2) * grad.cwiseAbs2();
  // Bias corrections in double: beta^t underflows gracefully and stays exact for long fits.
  const float step = static_cast<float>(c.learning_rate / (1.0 - std::pow(double(c.beta1), a.t)));
  const float v_scale = static_cast<float>(1.0 / std::sqrt(1.0 - std::pow(double(c.beta2), a.t)));
  params.array() -= step * a.m.array() / ((a.v.array().sqrt() * v_scale) + c.epsilon);
}

}  // namespace mimi
