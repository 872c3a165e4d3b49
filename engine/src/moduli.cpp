#include "dilatancy/moduli.hpp"

#include <Eigen/Dense>
#include <cmath>
#include <limits>

namespace dilatancy {

Moduli fit_moduli(const std::vector<double>& time, const std::vector<double>& stress,
                  double omega, double gamma0, double window) {
  const std::size_t n = time.size();
  Moduli m;
  if (n < 3 || gamma0 == 0.0 || omega == 0.0) {
    m.storage = m.loss = std::numeric_limits<double>::quiet_NaN();
    return m;
  }
  Eigen::MatrixXd a(n, 3);
  Eigen::VectorXd b(n);
  for (std::size_t k = 0; k < n; ++k) {
    a(k, 0) = 1.0;
    a(k, 1) = std::sin(omega * time[k]);
    a(k, 2) = std::cos(omega * time[k]);
    b(k) = stress[k];
  }
  const Eigen::Vector3d c = a.colPivHouseholderQr().solve(b);
  const double half = 0.5 * omega * window;
  const double sinc = half > 0 ? std::sin(half) / half : 1.0;
  m.offset = c(0);
  m.storage = c(1) / (gamma0 * sinc);
  m.loss = c(2) / (gamma0 * sinc);
  return m;
}

}  // namespace dilatancy
