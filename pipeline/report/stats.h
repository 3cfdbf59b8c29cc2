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

// Two-sided p-value of the paired sign-flip (randomisation) test of mean(d) = 0: under the null
// each difference is as likely +|d_i| as -|d_i|, so p is the share of the 2^n sign assignments
// whose |sum| reaches the observed |sum|. Exact up to 20 differences; beyond, the normal
// approximation of that distribution (variance sum of d_i^2). No assumption of normality, and
// ties (d_i = 0) are allowed; 1 when every difference is 0 or there is none.
double SignFlipPValue(const std::vector<double>& d);

// Holm's step-down adjustment of a family of p-values (same order as given): controls the
// chance of any false rejection at the nominal level whatever the dependence between the tests.
std::vector<double> HolmAdjust(const std::vector<double>& p);

}  // namespace semexp::report
