add_library(estimator INTERFACE)
target_include_directories(estimator INTERFACE ${PROJECT_SOURCE_DIR})
target_link_libraries(estimator INTERFACE Eigen3::Eigen)
