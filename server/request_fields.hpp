#pragma once
// Strict reading of request bodies for the service layer: every error names its field
// (InvalidParameter, 400) or the missing resource (ApiError 404).
#include <initializer_list>
#include <optional>
#include <string>

#include <nlohmann/json.hpp>

#include "store.hpp"

namespace dilatancy::service {

[[noreturn]] void no_sweep(Id id, const char* field = "id");
[[noreturn]] void no_job(Id id);

// Throws for any key of `body` outside `known` (and when body is not an object).
void check_keys(const Json& body, std::initializer_list<const char*> known);
// An integer field in [lo, hi] (5.0 is 5); `fallback` when absent, required without one.
long long integer_field(const Json& body, const char* key, long long lo, long long hi,
                        std::optional<long long> fallback);
// A string field, or nullopt when absent.
std::optional<std::string> text_field(const Json& body, const char* key);

}  // namespace dilatancy::service
