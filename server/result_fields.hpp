#pragma once
// The measured quantities of a result, as one table (issue 31), like the parameter table: it
// drives the keys the server reads from the engine's result, the stored columns (the store
// adds a missing one and fills it from the stored results, store.cpp), the rows of
// GET /api/results, the CSV, the aggregates, GET /api/result-fields (the Python client's
// columns, the page's choice of what to plot) and, through a test, the OpenAPI document. A new
// measured quantity is one entry here and its key in the engine's result (engine_json.cpp).
#include <array>
#include <cstddef>
#include <optional>
#include <string_view>

namespace dilatancy::service {

struct ResultField {
  const char* name;     // the engine result's key, the column, the REST and CSV key
  const char* unit;     // in d0 = m0 = kn = 1 ("" for a pure number)
  const char* meaning;  // what it is, and how the engine fills it
  bool required;        // every result has it (a number or null); else absent from older engines
};

inline constexpr std::array<ResultField, 7> kResultFields{{
    {"delta_phi", "", "density change: the mean of phi at Omega t = 2 n pi over the measured cycles, minus phi0 (eq. (11))", true},
    {"delta_phi_err", "", "the standard error of that mean over the measured cycles (one run's own error)", true},
    {"phi0", "", "the area fraction at the end of the relaxation under P (eq. (10))", true},
    {"storage_modulus", "kn", "G': the in-phase part of the walls' shear stress over the strain, fitted over the measured cycles; null without shear", true},
    {"loss_modulus", "kn", "G'': the out-of-phase part; null without shear", true},
    {"stroboscopic_msd", "d0^2", "the bulk disks' mean square non-affine displacement between consecutive Omega t = 2 n pi, averaged over the measured cycles (issue 31)", false},
    {"irreversible_fraction", "", "the fraction of bulk disks that moved more than 0.01 d0 over a cycle, averaged over the measured cycles (issue 31)", false},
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
  static_assert(I < kResultFieldCount, "no such result field (result_fields.hpp)");
  return I;
}
#define DILATANCY_RESULT_FIELD(name) ::dilatancy::service::checked_field<::dilatancy::service::result_field_index(name)>()

}  // namespace dilatancy::service
