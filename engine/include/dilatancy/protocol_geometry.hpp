#pragma once
// The paper's box and disks (section 2), as the protocol builds them: four sizes, the wall
// rows, the box height for φ_ini. Pure functions of the parameters, apart from the run
// (protocol.hpp), so that validation (params.cpp) reads them without the protocol.
namespace dilatancy {

// d0, 0.9 d0, 0.8 d0, 0.7 d0: N/4 bulk disks of each, in this order by index.
inline constexpr double kProtocolDiameters[4] = {1.0, 0.9, 0.8, 0.7};

// The paper places disks at 0.6, 0.5, 0.4 and 0.3 d0 — the final sizes minus 0.4 d0 — and
// grows them to 1, 0.9, 0.8, 0.7 d0: the diameter at growth progress 0 … 1, linear in that offset.
inline double placement_diameter(double final_d, double progress) { return final_d - 0.4 * (1.0 - progress); }

// N_w, the disks of each wall row: L0 = N_w d0, chosen so the box is about square at φ_ini.
int protocol_wall_disks(int n, double phi_ini);

// L_y for the bulk disks' area, N_w and φ_ini read as ProtocolParams::phi_ini_region says
// (0: eq. (10), the area of the bulk and N_w wall disks over L0 L_y; 1: the bulk over L0 L_y;
// 2: the bulk over L0 (L_y − d0), the strip between the walls' inner edges).
double protocol_box_height(double bulk_area, int n_wall, double phi_ini, int region);

}  // namespace dilatancy
