#pragma once
// The measured quantities of a protocol run, as one table (issue 31), like the parameter table
// (params.hpp): each is a number of ProtocolResult with its name, unit and meaning. It writes the
// result's JSON (engine_json.cpp) and, in the service, drives the keys read from a worker's
// report, the stored columns (added at open when missing, filled from the stored JSON), the rows
// of GET /api/results, the CSV, the aggregates, GET /api/result-fields (the Python client's
// columns, the page's choice of what to plot) and, through a test, the OpenAPI document. A new
// measured quantity is its ProtocolResult field, where the run fills it, and one entry here.
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

#include "dilatancy/protocol.hpp"

namespace dilatancy {

struct ResultField {
  const char* name;     // the result's JSON key, the stored column, the REST and CSV key
  const char* unit;     // in d0 = m0 = kn = 1 ("" for a pure number)
  const char* meaning;  // what it is, and how the engine fills it
  bool required;        // every result has it (a number or null); else absent from older engines
  double (*get)(const ProtocolResult&);
};

inline constexpr std::array<ResultField, 7> kResultFields{{
    {"delta_phi", "",
     "density change: the mean of phi at Omega t = 2 n pi over the measured cycles, minus phi0 (eq. (11))", true,
     [](const ProtocolResult& r) { return r.delta_phi; }},
    {"delta_phi_err", "", "the standard error of that mean over the measured cycles (one run's own error)", true,
     [](const ProtocolResult& r) { return r.delta_phi_err; }},
    {"phi0", "", "the area fraction at the end of the relaxation under P (eq. (10))", true,
     [](const ProtocolResult& r) { return r.phi0; }},
    {"storage_modulus", "kn",
     "G': the in-phase part of the walls' shear stress over the strain, fitted over the measured cycles; null "
     "without shear",
     true, [](const ProtocolResult& r) { return r.storage_modulus; }},
    {"loss_modulus", "kn", "G'': the out-of-phase part; null without shear", true,
     [](const ProtocolResult& r) { return r.loss_modulus; }},
    {"stroboscopic_msd", "d0^2",
     "the bulk disks' mean square non-affine displacement between consecutive Omega t = 2 n pi, averaged over the "
     "measured cycles (issue 31)",
     false, [](const ProtocolResult& r) { return r.stroboscopic_msd; }},
    {"irreversible_fraction", "",
     "the fraction of bulk disks that moved more than 0.01 d0 over a cycle, averaged over the measured cycles "
     "(issue 31)",
     false, [](const ProtocolResult& r) { return r.irreversible_fraction; }},
}};

inline constexpr std::size_t kResultFieldCount = kResultFields.size();

// A result's measured values, in the table's order; nullopt where null or absent.
using ResultValues = std::array<std::optional<double>, kResultFieldCount>;

// The table's index of a field; kResultFieldCount when it names none.
constexpr std::size_t result_field_index(std::string_view name) {
  for (std::size_t i = 0; i < kResultFieldCount; ++i)
    if (name == kResultFields[i].name) return i;
  return kResultFieldCount;
}

// A field's index where the code names one: a name the table lacks does not compile.
template <std::size_t I>
constexpr std::size_t checked_field() {
  static_assert(I < kResultFieldCount, "no such result field (dilatancy/result_fields.hpp)");
  return I;
}
#define DILATANCY_RESULT_FIELD(name) ::dilatancy::checked_field<::dilatancy::result_field_index(name)>()

}  // namespace dilatancy
