// A multilayer perceptron with ReLU hidden layers and a scalar output, float32, with hand-derived
// backprop. Batches are column-major: one example per column. All parameters live in one flat
// vector (per layer: W column-major, then b), so gradients and Adam work on one vector too.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "estimator/rng.h"

namespace mimi {

struct Mlp {
  std::vector<int> sizes;  // [inputs, hidden..., 1]
  Eigen::VectorXf params;
};

// Glorot-uniform weights and zero biases (TensorFlow's dense-layer defaults, as in the reference).
Mlp make_mlp(int inputs, int hidden_layers, int width, std::mt19937_64& rng);

inline int num_layers(const Mlp& m) {
  return static_cast<int>(m.sizes.size()) - 1;
}
long weight_offset(const std::vector<int>& sizes, int layer);
long bias_offset(const std::vector<int>& sizes, int layer);
long num_params(const std::vector<int>& sizes);

// Layer views into a flat vector laid out like Mlp::params (the parameters or a gradient).
Eigen::Map<Eigen::MatrixXf> layer_weights(const std::vector<int>& sizes, Eigen::VectorXf& flat,
                                          int layer);
Eigen::Map<const Eigen::MatrixXf> layer_weights(const std::vector<int>& sizes,
                                                const Eigen::VectorXf& flat, int layer);
Eigen::Map<Eigen::VectorXf> layer_bias(const std::vector<int>& sizes, Eigen::VectorXf& flat,
                                       int layer);
Eigen::Map<const Eigen::VectorXf> layer_bias(const std::vector<int>& sizes,
                                             const Eigen::VectorXf& flat, int layer);

// Preallocated activations and their gradients for up to `capacity` columns.
struct MlpWork {
  std::vector<Eigen::MatrixXf> act;   // act[l]: output of layer l (after ReLU if hidden)
  std::vector<Eigen::MatrixXf> grad;  // grad[l]: dL/d act[l]; see mlp_backward_to_first
  long cols = 0;                      // columns in use
};
MlpWork make_mlp_work(const Mlp& mlp, long capacity);

// Output row (1 x cols) of the last forward pass, and where its gradient goes before backward.
inline Eigen::Map<Eigen::RowVectorXf> mlp_output(MlpWork& w) {
  return {w.act.back().data(), w.cols};
}
inline Eigen::Map<Eigen::RowVectorXf> mlp_output_grad(MlpWork& w) {
  return {w.grad.back().data(), w.cols};
}

// Full forward pass over `cols` columns of `input` (sizes[0] x cols, column-major).
void mlp_forward(const Mlp& mlp, const float* input, long cols, MlpWork& w);
// Forward from layer `first` on, with act[first - 1] already filled for w.cols columns.
void mlp_forward_from(const Mlp& mlp, int first, MlpWork& w);

// Backward from grad.back() (dL/d output) down to layer 1: writes the gradients of layers
// 1..L into `g` and leaves dL/d(pre-activation of layer 0) in grad[0]. Layer 0's own gradient is
// the caller's (see critic.cpp, which exploits its structure).
void mlp_backward_to_first(const Mlp& mlp, MlpWork& w, Eigen::VectorXf& g);
// Full backward pass, including layer 0 from the same input as the forward pass.
void mlp_backward(const Mlp& mlp, const float* input, MlpWork& w, Eigen::VectorXf& g);

// out = sum of the columns of m, added in column order. (Eigen's rowwise().sum() starts its
// vectorised part at the destination's alignment, so its rounding depends on heap addresses.)
template <typename M, typename V>
void sum_columns(const M& m, V&& out) {
  out.setZero();
  for (Eigen::Index j = 0; j < m.cols(); ++j) out += m.col(j);
}

}  // namespace mimi
