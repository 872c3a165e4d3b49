#pragma once
// An error the API answers with a status other than 400-for-a-bad-field: the one exception
// handler (routes.cpp) turns it into {"error": message, "field": field or null}.
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>

namespace dilatancy::service {

class ApiError : public std::runtime_error {
 public:
  ApiError(int status, const std::string& message, std::optional<std::string> field = std::nullopt)
      : std::runtime_error(message), status_(status), field_(std::move(field)) {}
  int status() const noexcept { return status_; }
  const std::optional<std::string>& field() const noexcept { return field_; }

 private:
  int status_;
  std::optional<std::string> field_;
};

// 404s for what a request names and the store does not hold; `field` names where it named it.
[[noreturn]] inline void no_sweep(std::int64_t id, const char* field = "id") {
  throw ApiError(404, "no sweep " + std::to_string(id), field);
}
[[noreturn]] inline void no_job(std::int64_t id) { throw ApiError(404, "no job " + std::to_string(id), "id"); }

}  // namespace dilatancy::service
