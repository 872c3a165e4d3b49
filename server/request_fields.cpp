#include "request_fields.hpp"

#include <cmath>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"

namespace dilatancy::service {

[[noreturn]] void no_sweep(Id id, const char* field) {
  throw ApiError(404, "no sweep " + std::to_string(id), field);
}

[[noreturn]] void no_job(Id id) { throw ApiError(404, "no job " + std::to_string(id), "id"); }

long long integer_field(const Json& body, const char* key, long long lo, long long hi,
                        std::optional<long long> fallback) {
  const std::string range = "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
  if (!body.contains(key)) {
    if (fallback) return *fallback;
    throw InvalidParameter(key, "is required: " + range);
  }
  const Json& v = body[key];
  const double d = v.is_number() ? v.get<double>() : NAN;
  if (!(d == std::floor(d) && d >= static_cast<double>(lo) && d <= static_cast<double>(hi)))
    throw InvalidParameter(key, "must be " + range + ", got " + v.dump());
  return static_cast<long long>(d);
}

std::optional<std::string> text_field(const Json& body, const char* key) {
  if (!body.contains(key)) return std::nullopt;
  if (!body[key].is_string()) throw InvalidParameter(key, "must be a string, got " + body[key].dump());
  return body[key].get<std::string>();
}

void check_keys(const Json& body, std::initializer_list<const char*> known) {
  if (!body.is_object()) throw InvalidParameter("body", "must be a JSON object");
  std::string list;
  for (const char* k : known) list += (list.empty() ? "" : ", ") + std::string(k);
  for (const auto& item : body.items()) {
    bool ok = false;
    for (const char* k : known) ok = ok || item.key() == k;
    if (!ok) throw unknown_key("", item.key(), list);
  }
}

}  // namespace dilatancy::service
