// G′ and G″ from a stress signal with known moduli.
#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include <dilatancy/moduli.hpp>

namespace dilatancy {
namespace {

TEST(Moduli, RecoversKnownModuliFromWindowAveragedStress) {
  const double omega = 2 * std::numbers::pi * 1e-3, gamma0 = 1e-3;
  const double g1 = 0.05, g2 = 0.01, offset = 3e-6;
  const int samples = 200;  // over two cycles, each a window average
  const double window = 2 * (2 * std::numbers::pi / omega) / samples;
  std::vector<double> t, stress;
  for (int k = 0; k < samples; ++k) {
    const double a = k * window, b = a + window;
    // Exact window mean of σ0 + γ0 (G′ sin Ωt + G″ cos Ωt).
    const double mean_sin = (std::cos(omega * a) - std::cos(omega * b)) / (omega * window);
    const double mean_cos = (std::sin(omega * b) - std::sin(omega * a)) / (omega * window);
    t.push_back(0.5 * (a + b));
    stress.push_back(offset + gamma0 * (g1 * mean_sin + g2 * mean_cos));
  }
  const Moduli m = fit_moduli(t, stress, omega, gamma0, window);
  EXPECT_NEAR(m.storage, g1, 1e-9);
  EXPECT_NEAR(m.loss, g2, 1e-9);
  EXPECT_NEAR(m.offset, offset, 1e-12);
}

TEST(Moduli, UndefinedWithoutStrain) {
  const Moduli m = fit_moduli({1, 2, 3, 4}, {0, 0, 0, 0}, 1.0, 0.0, 0.0);
  EXPECT_TRUE(std::isnan(m.storage));
  EXPECT_TRUE(std::isnan(m.loss));
}

}  // namespace
}  // namespace dilatancy
