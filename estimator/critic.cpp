#include "estimator/critic.h"

#include <numeric>

#include "estimator/tuba.h"

namespace mimi {

Critic make_critic(int dx, int ds, int hidden_layers, int width, std::mt19937_64& rng) {
  Critic c;
  c.dx = dx;
  c.ds = ds;
  c.t = make_mlp(dx + 2 * ds, hidden_layers, width, rng);
  c.a = make_mlp(2 * ds, hidden_layers, width, rng);
  return c;
}

CriticBatch make_critic_batch(const Critic& c, long n, int negatives) {
  const int width = c.t.sizes[1];
  CriticBatch b;
  b.n = n;
  b.negatives = negatives;
  b.x = Eigen::MatrixXf::Zero(c.dx, n);
  b.ss = Eigen::MatrixXf::Zero(2 * c.ds, n);
  b.perm = Eigen::MatrixXi::Zero(n, negatives);
  b.px = Eigen::MatrixXf::Zero(width, n);
  b.qs = Eigen::MatrixXf::Zero(width, n);
  b.a_work = make_mlp_work(c.a, n);
  b.a_grad = Eigen::VectorXf::Zero(c.a.params.size());
  b.da = Eigen::RowVectorXf::Zero(n);
  return b;
}

ShardWork make_shard_work(const Critic& c, long max_examples, int negatives) {
  const long cols = max_examples * (negatives + 1);
  ShardWork w;
  w.t_work = make_mlp_work(c.t, cols);
  w.x_cols = Eigen::MatrixXf::Zero(c.dx, cols);
  w.dz_sum = Eigen::MatrixXf::Zero(c.t.sizes[1], max_examples);
  w.t_grad = Eigen::VectorXf::Zero(c.t.params.size());
  return w;
}

void draw_negatives(CriticBatch& b, std::mt19937_64& rng) {
  for (int k = 0; k < b.negatives; ++k) {
    auto p = b.perm.col(k);
    std::iota(p.begin(), p.end(), 0);
    shuffle_in_place(p, rng);
  }
}

void critic_prepare(const Critic& c, CriticBatch& b) {
  const auto W1 = layer_weights(c.t.sizes, c.t.params, 0);
  b.px.noalias() = W1.leftCols(c.dx) * b.x;
  b.qs.noalias() = W1.rightCols(2 * c.ds) * b.ss;
  b.qs.colwise() += layer_bias(c.t.sizes, c.t.params, 0);
  mlp_forward(c.a, b.ss.data(), b.n, b.a_work);
}

double critic_shard(const Critic& c, CriticBatch& b, long begin, long end, ShardWork& w,
                    float grad_scale) {
  const long m = end - begin;
  const int K = b.negatives;
  const long cols = m * (K + 1);
  // Columns: the m positives, then negative block k (k = 0..K-1) of m columns.
  MlpWork& tw = w.t_work;
  tw.cols = cols;
  const auto qs = b.qs.middleCols(begin, m);
  tw.act[0].leftCols(m) = (b.px.middleCols(begin, m) + qs).cwiseMax(0.0f);
  w.x_cols.leftCols(m) = b.x.middleCols(begin, m);
  for (int k = 0; k < K; ++k) {
    const auto src = b.perm.col(k).segment(begin, m);
    tw.act[0].middleCols(m * (k + 1), m) = (b.px(Eigen::all, src) + qs).cwiseMax(0.0f);
    if (grad_scale > 0.0f) w.x_cols.middleCols(m * (k + 1), m) = b.x(Eigen::all, src);
  }
  mlp_forward_from(c.t, 1, tw);

  const auto t = mlp_output(tw);
  const auto t_pos = t.head(m);
  const Eigen::Map<const Eigen::MatrixXf> t_neg(t.data() + m, m, K);
  const auto a = mlp_output(b.a_work).segment(begin, m);
  if (grad_scale <= 0.0f) return tuba_bound_sum(t_pos, t_neg, a);

  auto dt = mlp_output_grad(tw);
  Eigen::Map<Eigen::MatrixXf> dt_neg(dt.data() + m, m, K);
  const double sum = tuba_bound_sum_and_grad(t_pos, t_neg, a, grad_scale, dt.head(m), dt_neg,
                                             b.da.segment(begin, m));
  mlp_backward_to_first(c.t, tw, w.t_grad);

  // First layer: dW_x from every column's own x; the (s, s') part and the bias see the sum of
  // an example's K + 1 column gradients, since they share W_s [s; s'] + b1.
  const auto dz = tw.grad[0].leftCols(cols);
  auto dW1 = layer_weights(c.t.sizes, w.t_grad, 0);
  dW1.leftCols(c.dx).noalias() = dz * w.x_cols.leftCols(cols).transpose();
  auto g = w.dz_sum.leftCols(m);
  g = dz.leftCols(m);
  for (int k = 0; k < K; ++k) g += dz.middleCols(m * (k + 1), m);
  dW1.rightCols(2 * c.ds).noalias() = g * b.ss.middleCols(begin, m).transpose();
  sum_columns(g, layer_bias(c.t.sizes, w.t_grad, 0));
  return sum;
}

void critic_a_backward(const Critic& c, CriticBatch& b) {
  mlp_output_grad(b.a_work) = b.da;
  mlp_backward(c.a, b.ss.data(), b.a_work, b.a_grad);
}

}  // namespace mimi
