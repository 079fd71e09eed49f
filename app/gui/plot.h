// Small plots drawn with ImGui draw lists for the experimenter dashboard (ImGui 1.86 has line
// plots only): series of points over x with optional bands, and labelled axes.
#pragma once

#include <imgui.h>

#include <string>
#include <vector>

namespace mimi {

struct PlotSeries {
  std::vector<double> x, y;
  std::vector<double> lo, hi;  // a band around y, same size as y, or empty
  ImU32 color = IM_COL32(90, 160, 255, 255);
  bool lines = true, points = true;
};

struct PlotAxes {
  std::string title, x_label;
  double x_min = 0, x_max = 0;             // fixed x range; with x_min == x_max it follows the data
  const char* empty_text = "no data yet";  // shown while no series has a point
  // The y range follows the data (bands included), with a margin.
};

// Draws the plot in a box of the given size at the cursor and advances the cursor past it.
void draw_plot(const PlotAxes& axes, const std::vector<PlotSeries>& series, ImVec2 size);

}  // namespace mimi
