// The dense-layer kernels, included once per instruction set (dense_generic.cpp, dense_avx2.cpp,
// dense_avx512.cpp). Each includer defines MIMI_DENSE_ISA and MIMI_DENSE_TABLE first.

// Eigen's GEMM packs its operands into a scratch buffer, on the heap when it exceeds this limit.
// The shard batches (64 x ~1000 floats) need about 300 KB: keep it on the stack, so that the
// training loop never allocates.
#define EIGEN_STACK_ALLOCATION_LIMIT (1 << 20)
#include <Eigen/Core>

#include "estimator/dense.h"

namespace {

using Mat = Eigen::Map<Eigen::MatrixXf>;
using ConstMat = Eigen::Map<const Eigen::MatrixXf>;

Mat map(mimi::MatView m) {
  return Mat(m.data, m.rows, m.cols);
}
ConstMat map(mimi::ConstMatView m) {
  return ConstMat(m.data, m.rows, m.cols);
}

void forward(mimi::ConstMatView W_, const float* b_, mimi::ConstMatView in_, mimi::MatView out_,
             bool relu) {
  const ConstMat W = map(W_), in = map(in_);
  Mat out = map(out_);
  const Eigen::Map<const Eigen::VectorXf> b(b_, W.rows());
  out.noalias() = W * in;
  if (relu)
    out = (out.colwise() + b).cwiseMax(0.0f);
  else
    out.colwise() += b;
}

// A plain loop: the compiler turns it into a compare-and-mask for every ISA, which Eigen's
// select() does not do without SSE4.1 (its scalar fallback once took a third of a fit).
void relu_mask(mimi::ConstMatView out, mimi::MatView dout) {
  const long n = out.rows * out.cols;
  const float* o = out.data;
  float* d = dout.data;
  for (long i = 0; i < n; ++i) d[i] = o[i] > 0.0f ? d[i] : 0.0f;
}

void backward(mimi::ConstMatView W_, mimi::ConstMatView in_, mimi::ConstMatView out_,
              mimi::MatView dout_, mimi::MatView dW_, float* db_, mimi::MatView din_, bool relu) {
  const ConstMat W = map(W_), in = map(in_);
  Mat dz = map(dout_), dW = map(dW_);
  Eigen::Map<Eigen::VectorXf> db(db_, W.rows());
  if (relu) relu_mask(out_, dout_);
  dW.noalias() = dz * in.transpose();
  // Column by column, not dz.rowwise().sum(): Eigen vectorises that reduction from the
  // destination's alignment on, so its rounding would depend on heap addresses.
  db.setZero();
  for (Eigen::Index j = 0; j < dz.cols(); ++j) db += dz.col(j);
  if (din_.data) map(din_).noalias() = W.transpose() * dz;
}

}  // namespace

namespace mimi {
extern const DenseKernels MIMI_DENSE_TABLE;
const DenseKernels MIMI_DENSE_TABLE = {MIMI_DENSE_ISA, forward, backward, relu_mask};
}  // namespace mimi
