#include "estimator/mi_estimator.h"

#include <chrono>
#include <cmath>
#include <memory>
#include <numeric>
#include <stdexcept>
#include <vector>

#include "estimator/adam.h"
#include "estimator/critic.h"
#include "estimator/fork_join.h"

namespace mimi {

namespace {
using Clock = std::chrono::steady_clock;

double seconds_since(Clock::time_point& t) {
  const Clock::time_point now = Clock::now();
  const double s = std::chrono::duration<double>(now - t).count();
  t = now;
  return s;
}

void require(bool ok, const std::string& what) {
  if (!ok) throw std::invalid_argument("estimator config: " + what);
}

// Runs fn(0..tasks-1), on the pool when there is one.
template <typename Fn>
void run_tasks(ForkJoin* pool, int tasks, Fn& fn) {
  if (pool)
    pool->run(tasks, fn);
  else
    for (int i = 0; i < tasks; ++i) fn(i);
}

FitResult stopped(FitResult r, FitStatus status, std::string message) {
  r.status = status;
  r.message = std::move(message);
  r.score = std::nan("");
  return r;
}
}  // namespace

const char* to_string(FitStatus s) {
  switch (s) {
    case FitStatus::ok:
      return "ok";
    case FitStatus::diverged:
      return "diverged";
    case FitStatus::cancelled:
      return "cancelled";
  }
  return "?";
}

void check_config(const EstimatorConfig& c) {
  require(c.hidden_layers >= 1, "hidden_layers must be >= 1");
  require(c.hidden_units >= 1, "hidden_units must be >= 1");
  require(c.batch_size >= 2, "batch_size must be >= 2");
  require(c.negatives >= 1 && c.validation_negatives >= 1, "negatives must be >= 1");
  require(c.steps >= 1, "steps must be >= 1");
  require(c.learning_rate > 0.0f && std::isfinite(c.learning_rate), "learning_rate must be > 0");
  require(c.beta1 >= 0.0f && c.beta1 < 1.0f && c.beta2 >= 0.0f && c.beta2 < 1.0f,
          "Adam betas must be in [0, 1)");
  require(c.adam_epsilon > 0.0f, "adam_epsilon must be > 0");
  require(c.train_fraction > 0.0 && c.train_fraction < 1.0, "train_fraction must be in (0, 1)");
  require(c.min_validation_samples >= 2, "min_validation_samples must be >= 2");
  require(c.shards >= 1, "shards must be >= 1");
  require(c.threads >= 1, "threads must be >= 1");
}

FitResult fit_and_score(const TransitionSet& data, const EstimatorConfig& config,
                        std::uint64_t seed, const std::atomic<bool>* cancel, ForkJoin* pool,
                        FitProfile* profile) {
  const Clock::time_point start = Clock::now();
  Clock::time_point mark = start;
  FitProfile local_profile;
  FitProfile& prof = profile ? *profile : local_profile;
  check_config(config);
  check_finite(data);
  const auto cancelled = [&] { return cancel && cancel->load(std::memory_order_relaxed); };
  if (cancelled()) return stopped(FitResult{}, FitStatus::cancelled, "cancelled");

  std::mt19937_64 rng(seed);
  const SplitSets sets =
      split_and_standardize(data, config.train_fraction, config.min_validation_samples, rng);
  const TransitionSet& train = sets.train;
  const TransitionSet& val = sets.val;
  const long ds = train.s.rows();
  FitResult result;
  result.n_train = train.size();
  result.n_val = val.size();

  Critic critic = make_critic(static_cast<int>(train.x.rows()), static_cast<int>(ds),
                              config.hidden_layers, config.hidden_units, rng);
  const AdamConfig adam_config{config.learning_rate, config.beta1, config.beta2,
                               config.adam_epsilon};
  Adam adam_t = make_adam(adam_config, critic.t.params.size());
  Adam adam_a = make_adam(adam_config, critic.a.params.size());

  // Everything the loop touches is allocated here.
  const long B = std::min<long>(config.batch_size, result.n_train);
  const int shards = static_cast<int>(std::min<long>(config.shards, B));
  const long per_shard = (B + shards - 1) / shards;
  const auto shard_begin = [&](int i) { return B * i / shards; };
  CriticBatch batch = make_critic_batch(critic, B, config.negatives);
  std::vector<ShardWork> works(shards, make_shard_work(critic, per_shard, config.negatives));
  std::vector<double> shard_sums(shards);
  Eigen::VectorXf t_grad = Eigen::VectorXf::Zero(critic.t.params.size());
  std::unique_ptr<ForkJoin> own_pool;
  if (!pool && config.threads > 1) own_pool = std::make_unique<ForkJoin>(config.threads);
  if (!pool) pool = own_pool.get();
  // Minibatches walk through reshuffled epochs of the training split.
  std::vector<int> order(static_cast<size_t>(result.n_train));
  std::iota(order.begin(), order.end(), 0);
  size_t next = order.size();
  std::vector<int> idx(static_cast<size_t>(B));
  const float grad_scale = 1.0f / static_cast<float>(B);
  auto train_shard = [&](int i) {
    shard_sums[i] =
        critic_shard(critic, batch, shard_begin(i), shard_begin(i + 1), works[i], grad_scale);
  };
  prof.prepare += seconds_since(mark);

  for (int step = 0; step < config.steps; ++step) {
    if (cancelled()) return stopped(result, FitStatus::cancelled, "cancelled");
    for (int& j : idx) {
      if (next == order.size()) {
        shuffle_in_place(order, rng);
        next = 0;
      }
      j = order[next++];
    }
    batch.x = train.x(Eigen::all, idx);
    batch.ss.topRows(ds) = train.s(Eigen::all, idx);
    batch.ss.bottomRows(ds) = train.s_next(Eigen::all, idx);
    draw_negatives(batch, rng);
    critic_prepare(critic, batch);
    prof.batch += seconds_since(mark);

    run_tasks(pool, shards, train_shard);
    prof.critic += seconds_since(mark);

    // Shard gradients summed in shard order: the same bits whatever ran them.
    t_grad = works[0].t_grad;
    for (int i = 1; i < shards; ++i) t_grad += works[i].t_grad;
    critic_a_backward(critic, batch);
    double sum = 0.0;
    for (double s : shard_sums) sum += s;
    result.train_bound = sum / static_cast<double>(B);
    result.steps_done = step + 1;
    if (!std::isfinite(result.train_bound) || !t_grad.allFinite() || !batch.a_grad.allFinite())
      return stopped(result, FitStatus::diverged,
                     "the bound became non-finite at step " + std::to_string(step + 1));
    adam_step(adam_t, critic.t.params, t_grad);
    adam_step(adam_a, critic.a.params, batch.a_grad);
    prof.update += seconds_since(mark);
  }

  // The score: the bound on the whole validation split, its negatives shuffled within it,
  // computed in chunks of per_shard examples (chunk c handled by task c % shards).
  const long n_val = result.n_val;
  const int K = config.validation_negatives;
  CriticBatch vb = make_critic_batch(critic, n_val, K);
  vb.x = val.x;
  vb.ss.topRows(ds) = val.s;
  vb.ss.bottomRows(ds) = val.s_next;
  draw_negatives(vb, rng);
  critic_prepare(critic, vb);
  const long chunks = (n_val + per_shard - 1) / per_shard;
  std::vector<double> chunk_sums(static_cast<size_t>(chunks), 0.0);
  std::vector<ShardWork> val_works(shards, make_shard_work(critic, per_shard, K));
  std::atomic<bool> stop{false};
  auto val_task = [&](int i) {
    for (long c = i; c < chunks && !stop.load(std::memory_order_relaxed); c += shards) {
      if (cancelled()) stop.store(true);
      chunk_sums[c] = critic_shard(critic, vb, c * per_shard, std::min(n_val, (c + 1) * per_shard),
                                   val_works[i], 0.0f);
    }
  };
  run_tasks(pool, shards, val_task);
  if (stop.load()) return stopped(result, FitStatus::cancelled, "cancelled");
  double sum = 0.0;
  for (double s : chunk_sums) sum += s;
  result.score = sum / static_cast<double>(n_val);
  prof.validate += seconds_since(mark);
  result.seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (!std::isfinite(result.score))
    return stopped(result, FitStatus::diverged, "the validation bound is non-finite");
  return result;
}

}  // namespace mimi
