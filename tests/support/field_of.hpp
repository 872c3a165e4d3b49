#pragma once
// The field an InvalidParameter names, for tests of refused input; "(no error)" when f accepts.
#include <functional>
#include <string>

#include <dilatancy/errors.hpp>

namespace dilatancy::testing {

inline std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.field();
  }
  return "(no error)";
}

}  // namespace dilatancy::testing
