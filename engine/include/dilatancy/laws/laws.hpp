#pragma once
// The one list of contact laws, per slot. Everything that turns a run's choice of laws into
// code reads it: minimal_effects (which law a contact needs), describe (the law's name), the
// stepper's dispatch and the AVX-512 loop's instantiations. A new law is its own header, its
// name in law_ids.hpp and its type in the list below; nothing else changes.
//
// A law declares what it is and needs as data (as LAMMPS GRANULAR's sub-models do):
//   id, name                  its entry in law_ids.hpp and the word describe() prints;
//   history_size, needs_spin  (tangential) the per-pair state it keeps, whether spins move;
//   needed(contact)           (tangential) false where it would act as its slot's none law;
//   linearised(contact, geo)  its stiffness and dashpot about a geometry: the time-step limit's
//                             data (stability.hpp);
//   overlap_at_force(c, R*, f) (normal) the overlap that carries f, where the limit is taken.
#include <array>
#include <tuple>
#include <type_traits>

#include "dilatancy/contact.hpp"
#include "dilatancy/laws/law_ids.hpp"
#include "dilatancy/laws/normal_hertz_material.hpp"
#include "dilatancy/laws/normal_linear_dashpot.hpp"
#include "dilatancy/laws/tangential_coulomb_capped.hpp"
#include "dilatancy/laws/tangential_cundall_strack.hpp"
#include "dilatancy/laws/tangential_mindlin.hpp"
#include "dilatancy/laws/tangential_none.hpp"

namespace dilatancy {

template <class... Laws>
struct LawList {};

using NormalLaws = LawList<NormalLinearDashpot, NormalHertzMaterial>;
using TangentialLaws = LawList<TangentialNone, TangentialCundallStrack, TangentialCoulombCapped, TangentialMindlin>;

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

// The contacts a run may compile: each a normal and a tangential law that work together (a
// law made for one partner lists only that pair). Every place that turns a run's choice of
// laws into code — the reference path (contacts.cpp), the stepper (simulation.cpp), the AVX2
// and AVX-512 loops — goes through with_contact over this one list.
template <class... Contacts>
struct ContactList {};

using Contacts = ContactList<Contact<NormalLinearDashpot, TangentialNone>,
                             Contact<NormalLinearDashpot, TangentialCundallStrack>,
                             Contact<NormalLinearDashpot, TangentialCoulombCapped>,
                             Contact<NormalHertzMaterial, TangentialNone>,
                             Contact<NormalHertzMaterial, TangentialMindlin>>;

// Calls fn.template operator()<C>() for the contact C of the list made of these two laws, and
// returns what it returns; a value-initialised result (nullptr for a function pointer) when the
// list has no such pair, which each caller reports as an unknown law. Once per run.
template <class Fn>
decltype(auto) with_contact(NormalLaw normal, TangentialLaw tangential, Fn&& fn) {
  return [&]<class... Cs>(ContactList<Cs...>) -> decltype(auto) {
    using First = std::tuple_element_t<0, std::tuple<Cs...>>;
    using Result = decltype(fn.template operator()<First>());
    const auto is = [&]<class C>() { return C::Normal::id == normal && C::Tangential::id == tangential; };
    if constexpr (std::is_void_v<Result>) {
      (void)((is.template operator()<Cs>() ? (fn.template operator()<Cs>(), true) : false) || ...);
    } else {
      Result out{};
      (void)((is.template operator()<Cs>() ? (out = fn.template operator()<Cs>(), true) : false) || ...);
      return out;
    }
  }(Contacts{});
}

// The names of a slot's laws, in the enum's order: the allowed values of a parameter that
// chooses one (params.cpp, normal_law).
template <class... Laws>
constexpr auto law_names(LawList<Laws...>) {
  return std::array<const char*, sizeof...(Laws)>{Laws::name...};
}

template <class... Laws>
constexpr bool ids_are_positions(LawList<Laws...>) {
  int k = 0;
  return ((static_cast<int>(Laws::id) == k++) && ...);
}
static_assert(ids_are_positions(NormalLaws{}) && ids_are_positions(TangentialLaws{}),
              "each list holds every law of law_ids.hpp once, in the enum's order");

}  // namespace dilatancy
