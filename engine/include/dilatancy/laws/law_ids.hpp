#pragma once
// The names of the laws each slot of a contact can hold, as a run chooses them (EffectSet,
// ContactParams). The laws themselves, and the one list that maps these names to them, are in
// laws.hpp; a new law adds its name here and its type there.
namespace dilatancy {

enum class NormalLaw { linear_dashpot, hertz_material };
enum class TangentialLaw { none, cundall_strack, coulomb_capped, mindlin };

}  // namespace dilatancy
