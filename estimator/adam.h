// Adam (Kingma & Ba) on one flat parameter vector, PyTorch's formulation.
#pragma once

#include <Eigen/Core>

namespace mimi {

struct AdamConfig {
  float learning_rate = 1e-3f;
  float beta1 = 0.9f;
  float beta2 = 0.999f;
  float epsilon = 1e-8f;
};

struct Adam {
  AdamConfig config;
  Eigen::VectorXf m, v;  // first and second moment estimates
  int t = 0;
};

Adam make_adam(const AdamConfig& config, long num_params);

// One descent step: params -= lr * m_hat / (sqrt(v_hat) + eps).
void adam_step(Adam& adam, Eigen::VectorXf& params, const Eigen::VectorXf& grad);

}  // namespace mimi
