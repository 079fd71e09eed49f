add_library(envs STATIC cursor_env.cpp lunar_lander.cpp lander_pilot.cpp)
target_include_directories(envs PUBLIC ${PROJECT_SOURCE_DIR})
target_link_libraries(envs PUBLIC Eigen3::Eigen box2d::box2d)
