// Hand-derived backprop against central finite differences: the bound, the MLP, and the whole
// critic (T with its first-layer reuse, and a) on a batch with negatives.
#include <gtest/gtest.h>

#include <cmath>

#include "estimator/critic.h"
#include "estimator/dense.h"
#include "estimator/tuba.h"

namespace mimi {
namespace {

Eigen::MatrixXf random_matrix(long r, long c, std::mt19937_64& rng, float scale = 1.0f) {
  Eigen::MatrixXf m(r, c);
  for (float& v : m.reshaped()) v = uniform_float(rng, -scale, scale);
  return m;
}

void expect_close(double numeric, double analytic, const std::string& what) {
  EXPECT_NEAR(numeric, analytic, 2e-3 + 3e-2 * std::abs(analytic)) << what;
}

TEST(TubaBound, GradientsMatchFiniteDifferences) {
  std::mt19937_64 rng(1);
  const long m = 5, K = 4;
  Eigen::RowVectorXf t_pos = random_matrix(1, m, rng, 2.0f);
  Eigen::MatrixXf t_neg = random_matrix(m, K, rng, 2.0f);
  Eigen::RowVectorXf a = random_matrix(1, m, rng, 2.0f);
  Eigen::RowVectorXf dt_pos(m), da(m);
  Eigen::MatrixXf dt_neg(m, K);
  const float scale = 0.25f;
  const double sum = tuba_bound_sum_and_grad(t_pos, t_neg, a, scale, dt_pos, dt_neg, da);
  EXPECT_DOUBLE_EQ(sum, tuba_bound_sum(t_pos, t_neg, a));
  const auto loss = [&] { return -scale * tuba_bound_sum(t_pos, t_neg, a); };
  const float h = 1e-2f;
  auto check = [&](float& v, float analytic, const std::string& what) {
    const float saved = v;
    v = saved + h;
    const double up = loss();
    v = saved - h;
    const double down = loss();
    v = saved;
    expect_close((up - down) / (2 * h), analytic, what);
  };
  for (long j = 0; j < m; ++j) {
    check(t_pos[j], dt_pos[j], "t_pos");
    check(a[j], da[j], "a");
    for (long k = 0; k < K; ++k) check(t_neg(j, k), dt_neg(j, k), "t_neg");
  }
}

TEST(TubaBound, StableWhereNaiveExpOverflows) {
  // exp(200) overflows float, but T - a = 0.5: the bound is finite and exact.
  Eigen::RowVectorXf t_pos(1), a(1);
  Eigen::MatrixXf t_neg(1, 2);
  t_pos << 201.0f;
  t_neg << 200.5f, 200.5f;
  a << 200.0f;
  const double expected = 201.0 - (std::exp(0.5) + 200.0 - 1.0);
  EXPECT_NEAR(tuba_bound_sum(t_pos, t_neg, a), expected, 1e-9);
  // The bound of independent variables with the optimal critic (T = a = const) is 0.
  t_pos << 3.0f;
  t_neg << 3.0f, 3.0f;
  a << 3.0f;
  EXPECT_NEAR(tuba_bound_sum(t_pos, t_neg, a), 0.0, 1e-12);
}

// Loss of the whole critic on a batch, in the same way the fit computes it.
double critic_loss(const Critic& c, CriticBatch& b, std::vector<ShardWork>& works, bool grads) {
  critic_prepare(c, b);
  double sum = 0.0;
  const long half = b.n / 2;
  const float scale = grads ? 1.0f / static_cast<float>(b.n) : 0.0f;
  sum += critic_shard(c, b, 0, half, works[0], scale);
  sum += critic_shard(c, b, half, b.n, works[1], scale);
  if (grads) critic_a_backward(c, b);
  return -sum / static_cast<double>(b.n);
}

TEST(Critic, BackpropMatchesFiniteDifferences) {
  std::mt19937_64 rng(2);
  const int dx = 2, ds = 2, K = 3;
  const long n = 6;
  Critic c = make_critic(dx, ds, 2, 8, rng);
  // Non-zero biases so that every parameter matters.
  c.t.params += random_matrix(c.t.params.size(), 1, rng, 0.1f);
  c.a.params += random_matrix(c.a.params.size(), 1, rng, 0.1f);
  CriticBatch b = make_critic_batch(c, n, K);
  b.x = random_matrix(dx, n, rng);
  b.ss = random_matrix(2 * ds, n, rng);
  draw_negatives(b, rng);
  std::vector<ShardWork> works(2, make_shard_work(c, n - n / 2, K));
  critic_loss(c, b, works, true);
  const Eigen::VectorXf t_grad = works[0].t_grad + works[1].t_grad;
  const Eigen::VectorXf a_grad = b.a_grad;

  const float h = 1e-3f;
  auto check = [&](Eigen::VectorXf& params, const Eigen::VectorXf& grad, const char* net) {
    int checked = 0;
    for (long i = 0; i < params.size(); ++i) {
      const float saved = params[i];
      params[i] = saved + h;
      const double up = critic_loss(c, b, works, false);
      params[i] = saved - h;
      const double down = critic_loss(c, b, works, false);
      params[i] = saved;
      expect_close((up - down) / (2 * h), grad[i],
                   std::string(net) + " param " + std::to_string(i));
      ++checked;
    }
    EXPECT_EQ(checked, params.size());
  };
  check(c.t.params, t_grad, "T");
  check(c.a.params, a_grad, "a");
}

TEST(Critic, FirstLayerReuseEqualsTheFullInput) {
  // T on each column computed naively from [x_src; s; s'] must equal the shard's values.
  std::mt19937_64 rng(3);
  const int dx = 3, ds = 2, K = 4;
  const long n = 7;
  Critic c = make_critic(dx, ds, 2, 16, rng);
  CriticBatch b = make_critic_batch(c, n, K);
  b.x = random_matrix(dx, n, rng);
  b.ss = random_matrix(2 * ds, n, rng);
  draw_negatives(b, rng);
  ShardWork w = make_shard_work(c, n, K);
  critic_prepare(c, b);
  critic_shard(c, b, 0, n, w, 0.0f);
  const Eigen::RowVectorXf t = mlp_output(w.t_work);

  Eigen::MatrixXf full(dx + 2 * ds, n * (K + 1));
  for (long j = 0; j < n; ++j) {
    full.col(j) << b.x.col(j), b.ss.col(j);
    for (int k = 0; k < K; ++k) full.col(n * (k + 1) + j) << b.x.col(b.perm(j, k)), b.ss.col(j);
  }
  MlpWork naive = make_mlp_work(c.t, full.cols());
  mlp_forward(c.t, full.data(), full.cols(), naive);
  for (long i = 0; i < full.cols(); ++i)
    EXPECT_NEAR(t[i], mlp_output(naive)[i], 1e-5f * (1.0f + std::abs(t[i]))) << "column " << i;
}

TEST(Mlp, BackpropMatchesFiniteDifferences) {
  std::mt19937_64 rng(4);
  Mlp m = make_mlp(3, 3, 6, rng);
  m.params += random_matrix(m.params.size(), 1, rng, 0.1f);
  const Eigen::MatrixXf in = random_matrix(3, 9, rng);
  const Eigen::RowVectorXf weight = random_matrix(1, 9, rng);
  MlpWork w = make_mlp_work(m, 9);
  const auto loss = [&] {
    mlp_forward(m, in.data(), 9, w);
    return double(mlp_output(w).dot(weight));
  };
  loss();
  mlp_output_grad(w) = weight;
  Eigen::VectorXf g = Eigen::VectorXf::Zero(m.params.size());
  mlp_backward(m, in.data(), w, g);
  const float h = 1e-3f;
  for (long i = 0; i < m.params.size(); ++i) {
    const float saved = m.params[i];
    m.params[i] = saved + h;
    const double up = loss();
    m.params[i] = saved - h;
    const double down = loss();
    m.params[i] = saved;
    expect_close((up - down) / (2 * h), g[i], "param " + std::to_string(i));
  }
}

TEST(DenseKernels, EveryInstructionSetAgreesWithGeneric) {
  std::mt19937_64 rng(5);
  const Eigen::MatrixXf W = random_matrix(64, 64, rng), in = random_matrix(64, 300, rng);
  const Eigen::VectorXf b = random_matrix(64, 1, rng);
  const DenseKernels* generic = find_dense_kernels("generic");
  ASSERT_NE(generic, nullptr);
  Eigen::MatrixXf out_ref(64, 300), out(64, 300);
  generic->forward({W.data(), 64, 64}, b.data(), {in.data(), 64, 300}, {out_ref.data(), 64, 300},
                   true);
  EXPECT_TRUE(((out_ref.array() >= 0.0f)).all());
  for (const char* isa : {"avx2", "avx512"}) {
    const DenseKernels* k = find_dense_kernels(isa);
    if (!k) continue;
    k->forward({W.data(), 64, 64}, b.data(), {in.data(), 64, 300}, {out.data(), 64, 300}, true);
    EXPECT_LT((out - out_ref).cwiseAbs().maxCoeff(), 1e-4f) << isa;
  }
  EXPECT_NE(std::string(dense_kernels().isa), "");
}

}  // namespace
}  // namespace mimi
