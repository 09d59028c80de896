// SPDX-License-Identifier: Apache-2.0
// Distribution functions for the tests of a calibration's residuals and of a rig's change: the F
// distribution (through the regularised incomplete beta function), chi^2 and Kolmogorov's limit
// distribution.
#pragma once

#include <utility>
#include <vector>

namespace p4pcal::internal {

// I_x(a, b), the regularised incomplete beta function, a, b > 0, x in [0, 1]: Lentz's continued
// fraction (DLMF 8.17.22), with the symmetry I_x(a, b) = 1 - I_{1-x}(b, a) where it converges slowly.
double RegularizedIncompleteBeta(double a, double b, double x);

// P(F > f) for F ~ F(d1, d2): I_{d2 / (d2 + d1 f)}(d2 / 2, d1 / 2).
double FDistributionUpperTail(double f, double d1, double d2);

// P(X > x) for X ~ chi^2 with k >= 1 degrees of freedom, y = x / 2, in closed form: even k,
// e^(-y) sum_{j < k/2} y^j / j!; odd k, erfc(sqrt y) + e^(-y) sum_{j=1}^{(k-1)/2} y^(j-1/2) / Gamma(j + 1/2).
double ChiSquareUpperTail(double x, int k);

// P(sqrt(n) D_n > t) in the limit n -> infinity: 2 sum_k (-1)^(k-1) exp(-2 k^2 t^2) (Kolmogorov).
double KolmogorovUpperTail(double t);

// The standard normal distribution function.
double NormalCdf(double x);

// The value of rank round(share (n - 1)) among `values` (copied: nth_element reorders them), NaN
// when there is none; the median at share 0.5 (of an even count, the upper of the middle two).
double Percentile(std::vector<double> values, double share);
inline double Median(std::vector<double> values) { return Percentile(std::move(values), 0.5); }

}  // namespace p4pcal::internal
