#include "estimator/dense.h"

#include <cstdlib>
#include <cstring>
#include <initializer_list>

namespace mimi {

extern const DenseKernels dense_kernels_generic;
#if MIMI_X86_KERNELS
extern const DenseKernels dense_kernels_avx2;
extern const DenseKernels dense_kernels_avx512;
#endif

const DenseKernels* find_dense_kernels(const char* isa) {
  if (std::strcmp(isa, "generic") == 0) return &dense_kernels_generic;
#if MIMI_X86_KERNELS
  __builtin_cpu_init();
  if (std::strcmp(isa, "avx2") == 0 && __builtin_cpu_supports("avx2") &&
      __builtin_cpu_supports("fma"))
    return &dense_kernels_avx2;
  if (std::strcmp(isa, "avx512") == 0 && __builtin_cpu_supports("avx512f") &&
      __builtin_cpu_supports("fma"))
    return &dense_kernels_avx512;
#endif
  return nullptr;
}

static const DenseKernels& pick_dense_kernels() {
  if (const char* wanted = std::getenv("MIMI_ISA"))
    if (const DenseKernels* k = find_dense_kernels(wanted)) return *k;
  for (const char* isa : {"avx512", "avx2"})
    if (const DenseKernels* k = find_dense_kernels(isa)) return *k;
  return dense_kernels_generic;
}

const DenseKernels& dense_kernels() {
  static const DenseKernels& chosen = pick_dense_kernels();
  return chosen;
}

}  // namespace mimi
