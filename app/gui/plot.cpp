#include "app/gui/plot.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <limits>

namespace mimi {

namespace {
std::string format_tick(double v) {
  char buf[32];
  std::snprintf(buf, sizeof buf,
                std::abs(v) >= 100 || v == std::round(v) ? "%.0f"  // block numbers stay whole
                : std::abs(v) >= 1                       ? "%.2f"
                                                         : "%.3f",
                v);
  return buf;
}
}  // namespace

void draw_plot(const PlotAxes& axes, const std::vector<PlotSeries>& series, ImVec2 size) {
  ImDrawList* list = ImGui::GetWindowDrawList();
  const ImVec2 origin = ImGui::GetCursorScreenPos();
  const float line = ImGui::GetTextLineHeight();
  ImGui::TextUnformatted(axes.title.c_str());
  const ImVec2 box_min(origin.x + 62, origin.y + line + 6),
      box_max(origin.x + size.x - 8, origin.y + size.y - line - 6);

  double x0 = axes.x_min, x1 = axes.x_max;
  double y0 = std::numeric_limits<double>::infinity(), y1 = -y0;
  const bool auto_x = x0 == x1;
  if (auto_x) x0 = y0, x1 = y1;
  for (const PlotSeries& s : series) {
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      if (auto_x) x0 = std::min(x0, s.x[i]), x1 = std::max(x1, s.x[i]);
      y0 = std::min({y0, s.y[i], s.lo.empty() ? s.y[i] : s.lo[i]});
      y1 = std::max({y1, s.y[i], s.hi.empty() ? s.y[i] : s.hi[i]});
    }
  }
  list->AddRect(box_min, box_max, IM_COL32(110, 110, 120, 255));
  if (!std::isfinite(y0)) {
    list->AddText(ImVec2(box_min.x + 10, box_min.y + 10), IM_COL32(160, 160, 170, 255),
                  axes.empty_text);
    ImGui::SetCursorScreenPos(ImVec2(origin.x, origin.y + size.y));
    ImGui::Dummy(ImVec2(size.x, 0));
    return;
  }
  // The x labels name the data's ends (one point: its x once), not the padding around them.
  const std::string xl = format_tick(x0), xr = x1 > x0 ? format_tick(x1) : "";
  if (x1 <= x0) x0 -= 0.5, x1 += 0.5;
  const double margin = y1 > y0 ? 0.08 * (y1 - y0) : 0.5 * std::max(1e-3, std::abs(y0));
  y0 -= margin, y1 += margin;
  // The data area sits a point's width inside the box, so that points on the x range's ends show
  // whole.
  const float inset = 6.0f;
  const auto at = [&](double x, double y) {
    return ImVec2(static_cast<float>(box_min.x + inset +
                                     (x - x0) / (x1 - x0) * (box_max.x - box_min.x - 2 * inset)),
                  static_cast<float>(box_max.y - (y - y0) / (y1 - y0) * (box_max.y - box_min.y)));
  };
  const ImU32 label = IM_COL32(170, 170, 180, 255);
  for (const double y : {y0 + margin, y1 - margin}) {
    const std::string t = format_tick(y);
    const ImVec2 p = at(x0, y);
    list->AddText(ImVec2(box_min.x - 6 - ImGui::CalcTextSize(t.c_str()).x, p.y - line / 2), label,
                  t.c_str());
    list->AddLine(ImVec2(box_min.x, p.y), ImVec2(box_max.x, p.y), IM_COL32(60, 60, 68, 255));
  }
  list->AddText(ImVec2(box_min.x, box_max.y + 3), label, xl.c_str());
  list->AddText(ImVec2(box_max.x - ImGui::CalcTextSize(xr.c_str()).x, box_max.y + 3), label,
                xr.c_str());
  list->AddText(ImVec2((box_min.x + box_max.x - ImGui::CalcTextSize(axes.x_label.c_str()).x) / 2,
                       box_max.y + 3),
                label, axes.x_label.c_str());

  list->PushClipRect(box_min, box_max, true);
  for (const PlotSeries& s : series) {
    const ImU32 band = (s.color & 0x00FFFFFF) | (60u << IM_COL32_A_SHIFT);
    // The band as quads (it need not be convex), without anti-aliased edges, which would show as
    // seams.
    const ImDrawListFlags flags = list->Flags;
    list->Flags &= ~ImDrawListFlags_AntiAliasedFill;
    for (std::size_t i = 0; i + 1 < s.lo.size(); ++i) {
      const ImVec2 q[4] = {at(s.x[i], s.lo[i]), at(s.x[i + 1], s.lo[i + 1]),
                           at(s.x[i + 1], s.hi[i + 1]), at(s.x[i], s.hi[i])};
      list->AddConvexPolyFilled(q, 4, band);
    }
    list->Flags = flags;
    for (std::size_t i = 0; i < s.y.size(); ++i) {
      if (!std::isfinite(s.y[i])) continue;
      if (s.lines && i + 1 < s.y.size() && std::isfinite(s.y[i + 1]))
        list->AddLine(at(s.x[i], s.y[i]), at(s.x[i + 1], s.y[i + 1]), s.color, 2.0f);
      if (s.points) list->AddCircleFilled(at(s.x[i], s.y[i]), 3.5f, s.color);
    }
  }
  list->PopClipRect();
  ImGui::SetCursorScreenPos(ImVec2(origin.x, origin.y + size.y));
  ImGui::Dummy(ImVec2(size.x, 0));
}

}  // namespace mimi
