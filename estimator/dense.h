// Dense layers over column-major batches (one example per column), the hot path of the estimator.
// Eigen-free on purpose: the per-ISA kernel files include it beside their own renamed Eigen.
#pragma once

namespace mimi {

// A contiguous column-major float matrix in caller-owned memory.
struct MatView {
  float* data;
  long rows, cols;
};
struct ConstMatView {
  const float* data;
  long rows, cols;
};

struct DenseKernels {
  const char* isa;  // "generic", "avx2" or "avx512"
  // out = act(W in + b), act = ReLU or identity.
  void (*forward)(ConstMatView W, const float* b, ConstMatView in, MatView out, bool relu);
  // dout holds dL/d(out) and is overwritten with dL/d(pre-activation) (ReLU mask from out).
  // Then dW = dZ in^T, db = row sums of dZ, and din = W^T dZ unless din.data is null.
  void (*backward)(ConstMatView W, ConstMatView in, ConstMatView out, MatView dout, MatView dW,
                   float* db, MatView din, bool relu);
  // dout = 0 where out <= 0: the ReLU's gradient mask (out > 0 exactly when z > 0).
  void (*relu_mask)(ConstMatView out, MatView dout);
};

// The fastest set this CPU runs; the environment variable MIMI_ISA=generic|avx2|avx512 overrides
// it (for comparisons). Chosen once; results are bit-identical for a given set on a given machine.
const DenseKernels& dense_kernels();

// A named set, or nullptr when it was not built or this CPU cannot run it.
const DenseKernels* find_dense_kernels(const char* isa);

}  // namespace mimi
