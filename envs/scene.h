// A renderer-agnostic description of one frame: shapes in world coordinates, drawn in order.
// The GUI draws it with ImGui draw lists; app/scene_raster draws it to an image with OpenCV.
#pragma once

#include <Eigen/Core>
#include <algorithm>
#include <cstdint>
#include <string>
#include <variant>
#include <vector>

namespace mimi {

struct Color {
  std::uint8_t r = 0, g = 0, b = 0, a = 255;
};

struct ScenePolygon {
  std::vector<Eigen::Vector2f> points;
  Color fill;
  bool filled = true;
  Color outline;
  float outline_width = 0.0f;  // world units; 0 = no outline
};

struct SceneCircle {
  Eigen::Vector2f centre = Eigen::Vector2f::Zero();
  float radius = 0.0f;
  Color fill;
  bool filled = true;
  Color outline;
  float outline_width = 0.0f;
};

struct ScenePolyline {
  std::vector<Eigen::Vector2f> points;
  Color color;
  float width = 0.0f;  // world units
};

struct SceneText {
  Eigen::Vector2f position = Eigen::Vector2f::Zero();  // top-left corner
  std::string text;
  Color color;
  float height = 0.0f;  // world units
};

using SceneItem = std::variant<ScenePolygon, SceneCircle, ScenePolyline, SceneText>;

struct Scene {
  // The visible world rectangle; y points up.
  Eigen::Vector2f world_min = Eigen::Vector2f::Zero();
  Eigen::Vector2f world_max = Eigen::Vector2f::Ones();
  Color background;
  std::vector<SceneItem> items;

  void add(SceneItem item) { items.push_back(std::move(item)); }
};

// Where a scene lands in a width x height pixel area: the world rectangle fitted inside, aspect
// kept, centred; pixel y points down. The GUI and the OpenCV rasteriser share it.
struct SceneFit {
  float scale = 1.0f;  // pixels per world unit
  float offset_x = 0.0f, offset_y = 0.0f, height = 0.0f;
  Eigen::Vector2f to_pixels(const Eigen::Vector2f& p) const {
    return {offset_x + p.x() * scale, height - (offset_y + p.y() * scale)};
  }
};

inline SceneFit fit_scene(const Scene& scene, float width, float height) {
  const Eigen::Vector2f extent = scene.world_max - scene.world_min;
  const float scale = std::min(width / extent.x(), height / extent.y());
  return {scale, (width - extent.x() * scale) / 2 - scene.world_min.x() * scale,
          (height - extent.y() * scale) / 2 - scene.world_min.y() * scale, height};
}

}  // namespace mimi
