#pragma once
// Energy totals summed with Neumaier's compensation. A plain running sum of M terms carries about
// sqrt(M) half-ulps of its total in rounding, and every real change of the terms redraws it: at
// N = 8000 (640000 bonds) two nearby states' enthalpies differed by up to 7e-11 in rounding alone,
// twice what Newton allows a step to raise them (NewtonOptions::roundoff_energy), and a converging
// step was refused. Compensated, the total is good to about an ulp whatever M is.
#include <cmath>

namespace oedo {

class CompensatedSum {
 public:
  void add(double x) {
    const double t = sum_ + x;
    // The low-order part lost by the addition, from whichever operand is the larger.
    compensation_ += std::abs(sum_) >= std::abs(x) ? (sum_ - t) + x : (x - t) + sum_;
    sum_ = t;
  }
  void add(const CompensatedSum& other) {
    add(other.sum_);
    compensation_ += other.compensation_;
  }
  /// An infinite term (a contact past the hard limit) makes the total infinite, not NaN.
  double value() const { return std::isfinite(sum_) ? sum_ + compensation_ : sum_; }

 private:
  double sum_ = 0.0, compensation_ = 0.0;
};

}  // namespace oedo
