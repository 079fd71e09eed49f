# estimator: MLP + Adam, the TUBA lower bound, MI scoring of transition sets. Eigen only.
add_library(estimator STATIC
  adam.cpp
  critic.cpp
  csv_line.cpp
  dense.cpp
  dense_generic.cpp
  episode_csv.cpp
  fork_join.cpp
  mi_estimator.cpp
  mlp.cpp
  multi_seed.cpp
  transition_dataset.cpp
  tuba.cpp)
target_include_directories(estimator PUBLIC ${PROJECT_SOURCE_DIR})
# The kernels set Eigen's stack allocation limit before including Eigen, so no unity batch may
# include Eigen ahead of them.
set_source_files_properties(dense_generic.cpp PROPERTIES SKIP_UNITY_BUILD_INCLUSION ON)
target_link_libraries(estimator PUBLIC Eigen3::Eigen Threads::Threads)

# The dense layers are compute-bound float32 GEMMs. -march=native is not allowed (CI may run on
# another CPU), so the same Eigen code is also compiled for AVX2+FMA and AVX-512 and picked at run
# time (dense.cpp). Those files rename Eigen's namespace so their instantiations never mix with the
# baseline ones at link time. Having options of their own keeps them out of the unity batches too.
if(CMAKE_SYSTEM_PROCESSOR MATCHES "x86_64|AMD64|amd64" AND CMAKE_CXX_COMPILER_ID MATCHES "GNU|Clang")
  target_sources(estimator PRIVATE dense_avx2.cpp dense_avx512.cpp)
  set_source_files_properties(dense_avx2.cpp PROPERTIES COMPILE_OPTIONS "-mavx2;-mfma")
  # GCC 12 flags _mm512_undefined_ps inside its own avx512fintrin.h as (maybe-)uninitialized.
  set_source_files_properties(dense_avx512.cpp PROPERTIES
    COMPILE_OPTIONS "-mavx512f;-mfma;-Wno-maybe-uninitialized;-Wno-uninitialized")
  target_compile_definitions(estimator PRIVATE MIMI_X86_KERNELS=1)
endif()

# Sanitizer builds compile everything else at -O1, which halves their build time; the estimator
# trains networks in many tests, so it keeps -O2 (a later -O wins).
if(MIMI_SANITIZE)
  target_compile_options(estimator PRIVATE -O2)
endif()
