add_library(optimizer STATIC param_space.cpp)
target_include_directories(optimizer PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(optimizer PUBLIC Eigen3::Eigen)
