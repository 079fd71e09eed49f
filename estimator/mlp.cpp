#include "estimator/mlp.h"

#include <cmath>

#include "estimator/dense.h"

namespace mimi {

long weight_offset(const std::vector<int>& sizes, int layer) {
  long offset = 0;
  for (int l = 0; l < layer; ++l) offset += static_cast<long>(sizes[l] + 1) * sizes[l + 1];
  return offset;
}
long bias_offset(const std::vector<int>& sizes, int layer) {
  return weight_offset(sizes, layer) + static_cast<long>(sizes[layer]) * sizes[layer + 1];
}
long num_params(const std::vector<int>& sizes) {
  return weight_offset(sizes, static_cast<int>(sizes.size()) - 1);
}

Eigen::Map<Eigen::MatrixXf> layer_weights(const std::vector<int>& sizes, Eigen::VectorXf& flat,
                                          int layer) {
  return {flat.data() + weight_offset(sizes, layer), sizes[layer + 1], sizes[layer]};
}
Eigen::Map<const Eigen::MatrixXf> layer_weights(const std::vector<int>& sizes,
                                                const Eigen::VectorXf& flat, int layer) {
  return {flat.data() + weight_offset(sizes, layer), sizes[layer + 1], sizes[layer]};
}
Eigen::Map<Eigen::VectorXf> layer_bias(const std::vector<int>& sizes, Eigen::VectorXf& flat,
                                       int layer) {
  return {flat.data() + bias_offset(sizes, layer), sizes[layer + 1]};
}
Eigen::Map<const Eigen::VectorXf> layer_bias(const std::vector<int>& sizes,
                                             const Eigen::VectorXf& flat, int layer) {
  return {flat.data() + bias_offset(sizes, layer), sizes[layer + 1]};
}

Mlp make_mlp(int inputs, int hidden_layers, int width, std::mt19937_64& rng) {
  Mlp m;
  m.sizes.push_back(inputs);
  for (int l = 0; l < hidden_layers; ++l) m.sizes.push_back(width);
  m.sizes.push_back(1);
  m.params = Eigen::VectorXf::Zero(num_params(m.sizes));
  for (int l = 0; l < num_layers(m); ++l) {
    auto W = layer_weights(m.sizes, m.params, l);
    const float limit = std::sqrt(6.0f / static_cast<float>(W.rows() + W.cols()));
    for (float& v : W.reshaped()) v = uniform_float(rng, -limit, limit);
  }
  return m;
}

MlpWork make_mlp_work(const Mlp& mlp, long capacity) {
  MlpWork w;
  for (int l = 0; l < num_layers(mlp); ++l) {
    w.act.emplace_back(Eigen::MatrixXf::Zero(mlp.sizes[l + 1], capacity));
    w.grad.emplace_back(Eigen::MatrixXf::Zero(mlp.sizes[l + 1], capacity));
  }
  return w;
}

namespace {
ConstMatView view(const Eigen::Map<const Eigen::MatrixXf>& m) {
  return {m.data(), m.rows(), m.cols()};
}
ConstMatView cview(const Eigen::MatrixXf& m, long cols) {
  return {m.data(), m.rows(), cols};
}
MatView view(Eigen::MatrixXf& m, long cols) {
  return {m.data(), m.rows(), cols};
}
MatView view(Eigen::Map<Eigen::MatrixXf> m) {
  return {m.data(), m.rows(), m.cols()};
}
}  // namespace

void mlp_forward_from(const Mlp& mlp, int first, MlpWork& w) {
  const DenseKernels& k = dense_kernels();
  const int L = num_layers(mlp);
  for (int l = first; l < L; ++l)
    k.forward(view(layer_weights(mlp.sizes, mlp.params, l)),
              layer_bias(mlp.sizes, mlp.params, l).data(), cview(w.act[l - 1], w.cols),
              view(w.act[l], w.cols), l + 1 < L);
}

void mlp_forward(const Mlp& mlp, const float* input, long cols, MlpWork& w) {
  w.cols = cols;
  dense_kernels().forward(view(layer_weights(mlp.sizes, mlp.params, 0)),
                          layer_bias(mlp.sizes, mlp.params, 0).data(), {input, mlp.sizes[0], cols},
                          view(w.act[0], cols), num_layers(mlp) > 1);
  mlp_forward_from(mlp, 1, w);
}

void mlp_backward_to_first(const Mlp& mlp, MlpWork& w, Eigen::VectorXf& g) {
  const DenseKernels& k = dense_kernels();
  const int L = num_layers(mlp);
  for (int l = L - 1; l >= 1; --l)
    k.backward(view(layer_weights(mlp.sizes, mlp.params, l)), cview(w.act[l - 1], w.cols),
               cview(w.act[l], w.cols), view(w.grad[l], w.cols),
               view(layer_weights(mlp.sizes, g, l)), layer_bias(mlp.sizes, g, l).data(),
               view(w.grad[l - 1], w.cols), l + 1 < L);
  // Layer 0's ReLU mask (when it is a hidden layer), so grad[0] is dL/dz0.
  if (L > 1) k.relu_mask(cview(w.act[0], w.cols), view(w.grad[0], w.cols));
}

void mlp_backward(const Mlp& mlp, const float* input, MlpWork& w, Eigen::VectorXf& g) {
  mlp_backward_to_first(mlp, w, g);
  const auto dz = w.grad[0].leftCols(w.cols);
  const Eigen::Map<const Eigen::MatrixXf> in(input, mlp.sizes[0], w.cols);
  layer_weights(mlp.sizes, g, 0).noalias() = dz * in.transpose();
  sum_columns(dz, layer_bias(mlp.sizes, g, 0));
}

}  // namespace mimi
