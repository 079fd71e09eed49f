// Draws an envs Scene with an ImGui draw list (the participant view and the replay viewer).
#pragma once

#include <imgui.h>

#include "envs/scene.h"

namespace mimi {

// Fits the scene's world rectangle into [min, max] (aspect kept, centred) and draws its items in
// order. Polygons are filled as convex shapes, which every shape of the tasks' scenes is.
// Returns the fit, so callers can draw over the scene in world coordinates.
SceneFit draw_scene(ImDrawList* list, const Scene& scene, ImVec2 min, ImVec2 max, ImFont* font);

// A world point of a scene drawn at min with fit, in screen pixels.
inline ImVec2 scene_point(const SceneFit& fit, ImVec2 min, const Eigen::Vector2f& p) {
  const Eigen::Vector2f q = fit.to_pixels(p);
  return {min.x + q.x(), min.y + q.y()};
}

}  // namespace mimi
