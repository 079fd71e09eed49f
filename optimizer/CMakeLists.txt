# optimizer: parameter spaces, GP regression, acquisition functions, ask/tell Bayesian optimisation.
# LBFGSpp is header-only, in /usr/include (Debian liblbfgspp-dev); fail early if it is missing.
find_path(LBFGSPP_INCLUDE_DIR LBFGSB.h REQUIRED)
add_library(optimizer STATIC
  param_space.cpp
  matern_kernel.cpp
  gaussian_process.cpp
  acquisition.cpp
  bayes_optimizer.cpp
  benchmark_problems.cpp)
target_include_directories(optimizer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(optimizer PUBLIC Eigen3::Eigen nlohmann_json::nlohmann_json)
