// Draws a Scene into an OpenCV image without a display (for `mimi render`, videos and tests).
#pragma once

#include <opencv2/core.hpp>

#include "envs/scene.h"

namespace mimi {

// Around the world's rectangle, where the frame's aspect differs from the world's.
inline constexpr Color kSceneLetterbox{0, 0, 0};

// A BGR image of width x height pixels; the scene's world rectangle is fitted inside, aspect
// kept, centred, y up, with kSceneLetterbox around it.
cv::Mat rasterize_scene(const Scene& scene, int width, int height);

}  // namespace mimi
