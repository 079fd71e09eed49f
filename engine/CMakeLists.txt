add_library(engine STATIC interface.cpp cursor_user.cpp lander_user.cpp)
target_include_directories(engine PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(engine PUBLIC envs estimator optimizer Eigen3::Eigen)
