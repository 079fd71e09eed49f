// Dense kernels for AVX2+FMA CPUs (compiled with -mavx2 -mfma, see CMakeLists.txt). Eigen's
// namespace is renamed so these instantiations cannot replace the baseline ones at link time.
#define Eigen mimi_eigen_avx2
#define MIMI_DENSE_ISA "avx2"
#define MIMI_DENSE_TABLE dense_kernels_avx2
#include "estimator/dense_kernels.inc"
