// RCCA aggregates: contacts without overlap, connected, centred on their centre of mass; the
// radius of gyration at N_a = 16 and the fractal dimension against the paper.
#include <gtest/gtest.h>

#include <cmath>
#include <numeric>

#include "build_test_util.hpp"
#include "oedo/build/rcca.hpp"
#include "oedo/scene/errors.hpp"

namespace oedo {
namespace {

const PeriodicBox open_box = testing::lateral_box(1e9, 1e9);  // effectively no images

TEST(Rcca, ConnectedWithoutOverlapAndCentred) {
  Rng rng = make_stream(3, 2);
  for (double gap : {0.0, 0.1})
    for (int n : {1, 2, 3, 5, 7, 16, 33, 64}) {
      const auto x = rcca_aggregate(n, 1.0 + gap, rng);
      ASSERT_EQ(static_cast<int>(x.size()), n);
      if (n > 1) {
        EXPECT_GE(testing::min_pair_distance(x, open_box), 1.0 - 1e-9) << n;
      }
      std::vector<int> all(n);
      std::iota(all.begin(), all.end(), 0);
      EXPECT_TRUE(testing::connected(x, all, open_box, 1.0 + gap + 1e-9)) << n << " gap " << gap;
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (const auto& p : x) c += p / n;
      EXPECT_LT(c.norm(), 1e-12);
    }
}

TEST(Rcca, TwoSpheresTouch) {
  Rng rng = make_stream(3, 3);
  const auto x = rcca_aggregate(2, 1.0, rng);
  EXPECT_NEAR((x[0] - x[1]).norm(), 1.0, 1e-12);
  EXPECT_NEAR(radius_of_gyration(x), 0.5, 1e-12);
}

TEST(Rcca, BadInputThrows) {
  Rng rng = make_stream(3, 4);
  EXPECT_THROW(rcca_aggregate(0, 1.0, rng), InputError);
  EXPECT_THROW(rcca_aggregate(4, 0.9, rng), InputError);
}

// The paper (Sec. II B, from its Ref. [11]) quotes R_g/2a = 2.2 for N_a = 16. This generator,
// which follows the paper's recipe (every contact configuration equally likely), gives 2.00
// (sd 0.27 between aggregates; 5000 measured): the band is that mean +- 5 standard errors of a
// 200-aggregate mean. A compact cluster (R_g ~ 1.1) or a chain (4.6) is far outside.
TEST(Rcca, RadiusOfGyrationAtSixteen) {
  Rng rng = make_stream(1, 2);
  const int samples = 200;
  double sum = 0.0, sum2 = 0.0;
  for (int k = 0; k < samples; ++k) {
    const double rg = radius_of_gyration(rcca_aggregate(16, 1.0, rng));
    sum += rg;
    sum2 += rg * rg;
  }
  const double mean = sum / samples;
  const double sd = std::sqrt(sum2 / samples - mean * mean);
  EXPECT_NEAR(mean, 2.00, 0.1);
  EXPECT_GT(sd, 0.1);  // a random ensemble, not one shape
  EXPECT_LT(sd, 0.45);
}

// Slope of log <R_g> against log N_a over 4..64: 1 / D_f. Measured D_f = 1.79 (small clusters
// bend the fit down; over 16..256 it is 1.93): about 2 as the paper says, well apart from
// chains (1) and compact clusters (3).
TEST(Rcca, FractalDimensionAboutTwo) {
  Rng rng = make_stream(1, 2);
  std::vector<double> lx, ly;
  for (int n : {4, 8, 16, 32, 64}) {
    double sum = 0.0;
    const int samples = 400;
    for (int k = 0; k < samples; ++k) sum += radius_of_gyration(rcca_aggregate(n, 1.0, rng));
    lx.push_back(std::log(n));
    ly.push_back(std::log(sum / samples));
  }
  const double mx = std::accumulate(lx.begin(), lx.end(), 0.0) / lx.size();
  const double my = std::accumulate(ly.begin(), ly.end(), 0.0) / ly.size();
  double sxy = 0.0, sxx = 0.0;
  for (std::size_t k = 0; k < lx.size(); ++k) {
    sxy += (lx[k] - mx) * (ly[k] - my);
    sxx += (lx[k] - mx) * (lx[k] - mx);
  }
  const double D_f = sxx / sxy;
  EXPECT_GT(D_f, 1.7);
  EXPECT_LT(D_f, 2.4);
}

TEST(Rcca, SameStreamSameAggregate) {
  Rng a = make_stream(8, 2), b = make_stream(8, 2), c = make_stream(9, 2);
  const auto x = rcca_aggregate(16, 1.0, a);
  EXPECT_EQ(x, rcca_aggregate(16, 1.0, b));
  EXPECT_NE(x, rcca_aggregate(16, 1.0, c));
}

}  // namespace
}  // namespace oedo
