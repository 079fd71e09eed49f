// The two networks of the TUBA bound on a batch: the statistics network T(x, s, s') on the
// positive pair and K negatives of each example, and the baseline a(s, s').
//
// T's first layer is linear in [x; s; s'], so  W1 [x_k'; s; s'] = W_x x_k' + (W_s [s; s'] + b1):
// both parts are computed once per example (critic_prepare), and each of the K + 1 columns of an
// example is the sum of two of them. Only the layers above pay per negative.
//
// A batch is cut into shards (fixed example ranges) that run in parallel; their gradients are
// summed in shard order, so results do not depend on how many threads ran them.
#pragma once

#include <Eigen/Core>

#include "estimator/mlp.h"

namespace mimi {

struct Critic {
  int dx = 0, ds = 0;
  Mlp t;  // inputs [x; s; s'] (dx + 2 ds)
  Mlp a;  // inputs [s; s'] (2 ds)
};
Critic make_critic(int dx, int ds, int hidden_layers, int width, std::mt19937_64& rng);

// A batch of n examples with K negatives each, standardised, one example per column.
struct CriticBatch {
  long n = 0;
  int negatives = 0;
  Eigen::MatrixXf x;     // dx x n
  Eigen::MatrixXf ss;    // 2ds x n: [s; s']
  Eigen::MatrixXi perm;  // n x K: negative k of example j takes x from example perm(j, k)
  // Filled by critic_prepare:
  Eigen::MatrixXf px;      // W_x x, width x n
  Eigen::MatrixXf qs;      // W_s [s; s'] + b1, width x n
  MlpWork a_work;          // a over the n examples
  Eigen::VectorXf a_grad;  // gradient of a's parameters (critic_a_backward)
  Eigen::RowVectorXf da;   // dL/da per example, written by the shards
};
CriticBatch make_critic_batch(const Critic& c, long n, int negatives);

// Buffers of one shard: T over up to max_examples * (K + 1) columns.
struct ShardWork {
  MlpWork t_work;
  Eigen::MatrixXf x_cols;  // dx x cols: the x that fed each column (for dW_x)
  Eigen::MatrixXf
      dz_sum;  // width x max_examples: layer-1 gradient summed over an example's columns
  Eigen::VectorXf t_grad;  // gradient of T's parameters from this shard
};
ShardWork make_shard_work(const Critic& c, long max_examples, int negatives);

// Draws the K permutations of the batch (negatives by in-batch shuffles of x).
void draw_negatives(CriticBatch& b, std::mt19937_64& rng);

// First-layer parts of T and the forward pass of a, for the whole batch.
void critic_prepare(const Critic& c, CriticBatch& b);

// T over examples [begin, end) and the bound summed over them. With grad_scale > 0, also the
// gradients of L = -grad_scale * sum bound: T's into w.t_grad, dL/da into b.da[begin, end).
double critic_shard(const Critic& c, CriticBatch& b, long begin, long end, ShardWork& w,
                    float grad_scale);

// a's parameter gradient from b.da (after all shards ran), into b.a_grad.
void critic_a_backward(const Critic& c, CriticBatch& b);

}  // namespace mimi
