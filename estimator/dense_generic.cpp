// Dense kernels for any CPU, compiled with the project's default flags.
#define MIMI_DENSE_ISA "generic"
#define MIMI_DENSE_TABLE dense_kernels_generic
#include "estimator/dense_kernels.inc"
