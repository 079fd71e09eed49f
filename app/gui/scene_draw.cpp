#include "app/gui/scene_draw.h"

#include <algorithm>
#include <vector>

namespace mimi {

namespace {
ImU32 im_color(Color c) {
  return IM_COL32(c.r, c.g, c.b, c.a);
}
}  // namespace

SceneFit draw_scene(ImDrawList* list, const Scene& scene, ImVec2 min, ImVec2 max, ImFont* font) {
  const SceneFit fit = fit_scene(scene, max.x - min.x, max.y - min.y);
  // The world's own rectangle, not the letterbox around it: the lander's sky beside its ground
  // looked like more of the world, and a flag at its edge ran past the ground.
  const ImVec2 a = scene_point(fit, min, scene.world_min),
               b = scene_point(fit, min, scene.world_max);
  const ImVec2 world_min(std::min(a.x, b.x), std::min(a.y, b.y));
  const ImVec2 world_max(std::max(a.x, b.x), std::max(a.y, b.y));
  list->AddRectFilled(world_min, world_max, im_color(scene.background));
  list->PushClipRect(world_min, world_max, true);
  std::vector<ImVec2> points;
  const auto to_screen = [&](const std::vector<Eigen::Vector2f>& world) {
    points.clear();
    for (const auto& p : world) points.push_back(scene_point(fit, min, p));
  };
  for (const SceneItem& item : scene.items) {
    if (const auto* poly = std::get_if<ScenePolygon>(&item)) {
      to_screen(poly->points);
      if (poly->filled)
        list->AddConvexPolyFilled(points.data(), static_cast<int>(points.size()),
                                  im_color(poly->fill));
      if (poly->outline_width > 0)
        list->AddPolyline(points.data(), static_cast<int>(points.size()), im_color(poly->outline),
                          ImDrawFlags_Closed, poly->outline_width * fit.scale);
    } else if (const auto* circle = std::get_if<SceneCircle>(&item)) {
      const ImVec2 c = scene_point(fit, min, circle->centre);
      const float r = circle->radius * fit.scale;
      if (circle->filled) list->AddCircleFilled(c, r, im_color(circle->fill), 48);
      if (circle->outline_width > 0)
        list->AddCircle(c, r, im_color(circle->outline), 48, circle->outline_width * fit.scale);
    } else if (const auto* line = std::get_if<ScenePolyline>(&item)) {
      to_screen(line->points);
      list->AddPolyline(points.data(), static_cast<int>(points.size()), im_color(line->color),
                        ImDrawFlags_None, line->width * fit.scale);
    } else if (const auto* text = std::get_if<SceneText>(&item)) {
      list->AddText(font, text->height * fit.scale, scene_point(fit, min, text->position),
                    im_color(text->color), text->text.c_str());
    }
  }
  list->PopClipRect();
  return fit;
}

}  // namespace mimi
