#pragma once
// The stroboscopic displacement (issue 31): each bulk disk's displacement between two
// consecutive Ωt = 2nπ of the shear, where the drive is back at zero strain. Below yielding the
// disks come back (a reversible, elastic or affine-only response); past it they rearrange and
// do not. The paper's last statement — the onset of dilatancy follows the yielding point, not
// the softening point γ_S — is tested with it (docs/model.md, "The stroboscopic displacement").
//
// Non-affine: at Ωt = 2nπ the walls' x shift is zero, but the box height L_y may have changed
// (the packing dilates or compacts); a disk's height is taken as its place between the walls,
// (y − y_bottom) / L_y, times the first frame's L_y, so a uniform compression moves nobody. x is
// periodic: the minimum image of Δx.
#include <cstddef>
#include <vector>

#include "dilatancy/state.hpp"

namespace dilatancy {

// A disk "did not come back" when it moved more than this over a cycle, in d0: well above the
// reversible regime's residual creep, well below a rearrangement's (a fraction of a diameter).
inline constexpr double kReturnTolerance = 0.01;

// The bulk disks' positions by identity (State::particles::tag), with the walls' frame.
struct StroboscopicFrame {
  std::vector<double> x, y;  // indexed by tag
  double lx = 0, y_bottom = 0, height = 0;
};

StroboscopicFrame stroboscopic_frame(const State& s);

struct StroboscopicStep {
  double msd = 0;                    // mean over the bulk disks of |Δr|², in d0²
  double irreversible_fraction = 0;  // of the bulk disks with |Δr| > tolerance
};

// From `before` to `after` (the same disks): the non-affine displacement as above.
StroboscopicStep stroboscopic_step(const StroboscopicFrame& before, const StroboscopicFrame& after,
                                   double tolerance = kReturnTolerance);

}  // namespace dilatancy
