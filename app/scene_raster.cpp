#include "app/scene_raster.h"

#include <algorithm>
#include <cmath>
#include <opencv2/imgproc.hpp>

namespace mimi {

namespace {
// Fixed-point sub-pixel precision for OpenCV's anti-aliased drawing.
constexpr int kShift = 4;
constexpr double kSub = 1 << kShift;

struct WorldToPixels {
  SceneFit fit;
  cv::Point at(const Eigen::Vector2f& p) const {
    const Eigen::Vector2f q = fit.to_pixels(p);
    return {static_cast<int>(std::lround(q.x() * kSub)),
            static_cast<int>(std::lround(q.y() * kSub))};
  }
  int thickness(float world_width) const {
    return std::max(1, static_cast<int>(std::lround(world_width * fit.scale)));
  }
};

cv::Scalar bgr(Color c) {
  return cv::Scalar(c.b, c.g, c.r);
}

std::vector<cv::Point> pixels(const WorldToPixels& w, const std::vector<Eigen::Vector2f>& points) {
  std::vector<cv::Point> out;
  out.reserve(points.size());
  for (const auto& p : points) out.push_back(w.at(p));
  return out;
}
}  // namespace

cv::Mat rasterize_scene(const Scene& scene, int width, int height) {
  cv::Mat frame(height, width, CV_8UC3, bgr(kSceneLetterbox));
  const SceneFit fit = fit_scene(scene, static_cast<float>(width), static_cast<float>(height));
  // Only the world's own rectangle has the scene's background, as in the window: the lander's sky
  // beside its ground would look like more of the world. Drawing into that view clips to it.
  const Eigen::Vector2f a = fit.to_pixels(scene.world_min), b = fit.to_pixels(scene.world_max);
  const auto px = [](float v) { return static_cast<int>(std::lround(v)); };
  const cv::Rect world =
      cv::Rect(cv::Point(px(std::min(a.x(), b.x())), px(std::min(a.y(), b.y()))),
               cv::Point(px(std::max(a.x(), b.x())), px(std::max(a.y(), b.y())))) &
      cv::Rect(0, 0, width, height);
  if (world.empty()) return frame;
  cv::Mat image = frame(world);
  image.setTo(bgr(scene.background));
  // The view's pixels count from the world rectangle's top-left corner.
  const WorldToPixels w{{fit.scale, fit.offset_x - static_cast<float>(world.x),
                         fit.offset_y - static_cast<float>(height - world.br().y),
                         static_cast<float>(world.height)}};
  const double scale = w.fit.scale;

  for (const SceneItem& item : scene.items) {
    if (const auto* poly = std::get_if<ScenePolygon>(&item)) {
      const std::vector<cv::Point> pts = pixels(w, poly->points);
      if (poly->filled) cv::fillPoly(image, std::vector{pts}, bgr(poly->fill), cv::LINE_AA, kShift);
      if (poly->outline_width > 0)
        cv::polylines(image, std::vector{pts}, true, bgr(poly->outline),
                      w.thickness(poly->outline_width), cv::LINE_AA, kShift);
    } else if (const auto* circle = std::get_if<SceneCircle>(&item)) {
      const int r = static_cast<int>(std::lround(circle->radius * scale * kSub));
      if (circle->filled)
        cv::circle(image, w.at(circle->centre), r, bgr(circle->fill), cv::FILLED, cv::LINE_AA,
                   kShift);
      if (circle->outline_width > 0)
        cv::circle(image, w.at(circle->centre), r, bgr(circle->outline),
                   w.thickness(circle->outline_width), cv::LINE_AA, kShift);
    } else if (const auto* line = std::get_if<ScenePolyline>(&item)) {
      cv::polylines(image, std::vector{pixels(w, line->points)}, false, bgr(line->color),
                    w.thickness(line->width), cv::LINE_AA, kShift);
    } else if (const auto* text = std::get_if<SceneText>(&item)) {
      // Hershey fonts are about 22 px tall at scale 1; position is the top-left corner.
      const double font_scale = text->height * scale / 22.0;
      cv::Point origin = w.at(text->position);
      origin = {origin.x / static_cast<int>(kSub),
                origin.y / static_cast<int>(kSub) + static_cast<int>(text->height * scale)};
      cv::putText(image, text->text, origin, cv::FONT_HERSHEY_SIMPLEX, font_scale, bgr(text->color),
                  std::max(1, static_cast<int>(font_scale * 2)), cv::LINE_AA);
    }
  }
  return frame;
}

}  // namespace mimi
