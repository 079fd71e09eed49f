// Small statistics for study summaries.
#pragma once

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

}  // namespace mimi
