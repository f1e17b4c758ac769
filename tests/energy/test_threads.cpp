// Threaded evaluation (chunks.hpp): for a given thread count the enthalpy, gradient and Hessian
// repeat bit for bit; across counts they agree to round-off (only the order of the sums changes).
#include <gtest/gtest.h>

#include "oedo/energy/enthalpy.hpp"
#include "support/small_sediment.hpp"

namespace oedo {
namespace {

using testing::small_sediment;
using Sediment = testing::SmallSediment;

Evaluation evaluate(const Sediment& s, int threads) {
  return Enthalpy(s.model, 0.3 * s.model.P_o, threads).evaluate(s.state, DofMap::build(s.state, s.model), Need::hessian);
}

Eigen::MatrixXd dense(const Evaluation& ev, int n) { return Eigen::MatrixXd(ev.hessian(n)); }

TEST(Threads, AGivenThreadCountRepeatsBitForBit) {
  const Sediment s = small_sediment();
  ASSERT_GT(s.state.bonds.size(), 1000);
  const Evaluation a = evaluate(s, 2), b = evaluate(s, 2);
  EXPECT_EQ(a.energy.total(), b.energy.total());
  EXPECT_TRUE(a.gradient == b.gradient);
  ASSERT_EQ(a.triplets.size(), b.triplets.size());
  for (std::size_t k = 0; k < a.triplets.size(); ++k) ASSERT_EQ(a.triplets[k].value(), b.triplets[k].value()) << k;
}

TEST(Threads, CountsAgreeToRoundOff) {
  const Sediment s = small_sediment();
  const int n = DofMap::build(s.state, s.model).size;
  const Evaluation one = evaluate(s, 1);
  for (int threads : {2, 3, 7}) {
    const Evaluation many = evaluate(s, threads);
    EXPECT_NEAR(many.energy.total(), one.energy.total(), 1e-13 * std::abs(one.energy.total())) << threads;
    EXPECT_EQ(many.contacts, one.contacts);
    EXPECT_LE((many.gradient - one.gradient).cwiseAbs().maxCoeff(), 1e-12 * one.gradient.cwiseAbs().maxCoeff())
        << threads;
    EXPECT_LE((dense(many, n) - dense(one, n)).cwiseAbs().maxCoeff(), 1e-12 * dense(one, n).cwiseAbs().maxCoeff())
        << threads;
  }
}

}  // namespace
}  // namespace oedo
