#pragma once

#include <vector>

namespace semexp::report {

// Mean of a sample and the half-width of its two-sided 95 % confidence interval (Student t,
// n − 1 degrees of freedom); half_width is 0 for a single value.
struct Summary {
  double mean = 0;
  double half_width = 0;
  int n = 0;
};

Summary Summarize(const std::vector<double>& values);

// The 0.975 quantile of Student's t with `df` degrees of freedom (df >= 1).
double StudentT975(int df);

}  // namespace semexp::report
