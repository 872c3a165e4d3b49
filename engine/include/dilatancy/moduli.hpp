#pragma once
// Storage and loss moduli from the stress–strain cycle. For γ(t) = γ0 sin Ωt the stress is
// fitted by least squares as σ(t) = σ0 + γ0 (G′ sin Ωt + G″ cos Ωt) (the fundamental of its
// Fourier series), which is the usual definition of G′ and G″ for oscillatory shear.
#include <vector>

namespace dilatancy {

struct Moduli {
  double storage = 0;  // G′
  double loss = 0;     // G″
  double offset = 0;   // σ0
};

// `time` are the midpoints of averaging windows of length `window` (0 for point samples);
// an average over a window damps the fundamental by sinc(Ω window / 2), which is undone.
Moduli fit_moduli(const std::vector<double>& time, const std::vector<double>& stress,
                  double omega, double gamma0, double window);

}  // namespace dilatancy
