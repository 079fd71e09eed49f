cmake_minimum_required(VERSION 3.25)
project(mimi_studio VERSION 0.1.0 LANGUAGES CXX)

set(CMAKE_CXX_STANDARD 20)
set(CMAKE_CXX_STANDARD_REQUIRED ON)
set(CMAKE_CXX_EXTENSIONS OFF)
set(CMAKE_EXPORT_COMPILE_COMMANDS ON)
if(NOT CMAKE_BUILD_TYPE)
  set(CMAKE_BUILD_TYPE Release)
endif()
# Unity builds: CMake compiles each target's sources in batches of 8, so the heavy headers (Eigen,
# nlohmann-json, CLI11, spdlog, GoogleTest) are compiled once a batch, not once a file. A clean
# build takes less than half the time, which keeps CI in its budget. Configure with
# -DCMAKE_UNITY_BUILD=OFF to rebuild one file at a time while editing.
if(NOT DEFINED CMAKE_UNITY_BUILD)
  set(CMAKE_UNITY_BUILD ON)
endif()

# MIMI_SANITIZE: "" (off), "address" (ASan+UBSan) or "thread" (TSan).
set(MIMI_SANITIZE "" CACHE STRING "Sanitizer build: address or thread")
add_compile_options(-Wall -Wextra)
if(MIMI_SANITIZE STREQUAL "address")
  add_compile_options(-fsanitize=address,undefined -fno-omit-frame-pointer -fno-sanitize-recover=undefined)
  add_link_options(-fsanitize=address,undefined)
elseif(MIMI_SANITIZE STREQUAL "thread")
  add_compile_options(-fsanitize=thread -fno-omit-frame-pointer)
  add_link_options(-fsanitize=thread)
endif()

find_package(Eigen3 3.4 REQUIRED NO_MODULE)
find_package(box2d REQUIRED)
find_package(SQLite3 REQUIRED)
find_package(spdlog REQUIRED)
find_package(nlohmann_json REQUIRED)
find_package(CLI11 REQUIRED)
find_package(OpenCV REQUIRED COMPONENTS core imgproc imgcodecs videoio dnn)
find_package(Threads REQUIRED)

add_subdirectory(envs)
add_subdirectory(estimator)
add_subdirectory(optimizer)
add_subdirectory(engine)
add_subdirectory(vision)
add_subdirectory(app)

option(MIMI_BUILD_TESTS "Build the GoogleTest suites" ON)
if(MIMI_BUILD_TESTS)
  enable_testing()
  find_package(GTest REQUIRED)
  add_subdirectory(tests)
endif()
