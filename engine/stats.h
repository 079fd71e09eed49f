// Small statistics for study summaries.
#pragma once

#include <optional>
#include <utility>
#include <vector>

namespace mimi {

double mean(const std::vector<double>& values);  // NaN when empty
// Standard error of the mean (sample sd / sqrt(n)); NaN for fewer than 2 values.
double standard_error(const std::vector<double>& values);
// The q-quantile (0..1) by linear interpolation between order statistics; NaN when empty.
double percentile(std::vector<double> values, double q);
// Spearman's rank correlation, ties given their average rank; NaN for fewer than 2 pairs, a
// constant side, or unequal sizes.
double spearman(const std::vector<double>& a, const std::vector<double>& b);
// The means of values[0], values[2], ... and of values[1], values[3], ...: the two halves a
// split-half reliability compares. nullopt for fewer than 2 values.
std::optional<std::pair<double, double>> even_odd_means(const std::vector<double>& values);
// How long the rest of a session should take at its pace so far: episodes_run episodes in elapsed
// seconds (breaks and questionnaires included), episodes_left to go. nullopt until 3 have run.
std::optional<double> seconds_to_go(double elapsed, int episodes_run, int episodes_left);

}  // namespace mimi
