// Dense kernels for AVX-512 CPUs (compiled with -mavx512f -mfma, see CMakeLists.txt). Eigen's
// namespace is renamed so these instantiations cannot replace the baseline ones at link time.
#define Eigen mimi_eigen_avx512
#define MIMI_DENSE_ISA "avx512"
#define MIMI_DENSE_TABLE dense_kernels_avx512
#include "estimator/dense_kernels.inc"
