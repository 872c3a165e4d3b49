#pragma once
// Verlet pair list with a skin, built from a cell list (Allen & Tildesley, "Computer
// Simulation of Liquids", sec. 5.3). Rebuilt once some particle has moved more than half the
// skin since the last build, so no contact can be missed in between.
#include "dilatancy/state.hpp"

namespace dilatancy {

// Rebuilds s.pairs, wrapping bulk positions into the periodic box first. Tangential history of
// pairs present before and after is carried over; pairs new to the list start with none.
// Wall–wall pairs are never listed: the walls are rigid.
void build_pairs(State& s);

class StepTeam;
// The same build with the pair search and the carried history split over a team's members
// (a run's threads, step/team.hpp): the same list, bit for bit. Called outside a team job.
void build_pairs(State& s, StepTeam* team);

// True when some particle has moved more than skin/2 since the last build (or none was built).
bool needs_rebuild(const State& s);

}  // namespace dilatancy
