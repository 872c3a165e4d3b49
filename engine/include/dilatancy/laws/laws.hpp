#pragma once
// The one list of contact laws, per slot. Everything that turns a run's choice of laws into
// code reads it: minimal_effects (which law a contact needs), describe (the law's name), the
// stepper's dispatch and the AVX-512 loop's instantiations. A new law is its own header, its
// name in law_ids.hpp and its type in the list below; nothing else changes.
//
// A law declares what it is and needs as data (as LAMMPS GRANULAR's sub-models do):
//   id, name                  its entry in law_ids.hpp and the word describe() prints;
//   history_size, needs_spin  (tangential) the per-pair state it keeps, whether spins move;
//   needed(contact)           (tangential) false where it would act as its slot's none law.
#include <tuple>
#include <type_traits>

#include "dilatancy/laws/law_ids.hpp"
#include "dilatancy/laws/normal_linear_dashpot.hpp"
#include "dilatancy/laws/tangential_coulomb_capped.hpp"
#include "dilatancy/laws/tangential_cundall_strack.hpp"
#include "dilatancy/laws/tangential_none.hpp"

namespace dilatancy {

template <class... Laws>
struct LawList {};

using NormalLaws = LawList<NormalLinearDashpot>;
using TangentialLaws = LawList<TangentialNone, TangentialCundallStrack, TangentialCoulombCapped>;

// Calls fn.template operator()<Law>() for the law of the list whose id is `id`, and returns
// what it returns. Once per run, not per contact: this is how a run's choice becomes a compiled
// specialisation. The static_assert below keeps each list in the order of its enum.
template <class... Laws, class Id, class Fn>
decltype(auto) with_law(LawList<Laws...>, Id id, Fn&& fn) {
  using First = std::tuple_element_t<0, std::tuple<Laws...>>;
  using Result = decltype(fn.template operator()<First>());
  if constexpr (std::is_void_v<Result>) {
    (void)((Laws::id == id ? (fn.template operator()<Laws>(), true) : false) || ...);
  } else {
    Result out{};
    (void)((Laws::id == id ? (out = fn.template operator()<Laws>(), true) : false) || ...);
    return out;
  }
}

template <class... Laws>
constexpr bool ids_are_positions(LawList<Laws...>) {
  int k = 0;
  return ((static_cast<int>(Laws::id) == k++) && ...);
}
static_assert(ids_are_positions(NormalLaws{}) && ids_are_positions(TangentialLaws{}),
              "each list holds every law of law_ids.hpp once, in the enum's order");

}  // namespace dilatancy
