#pragma once
// An error the API answers with a status other than 400-for-a-bad-field: the one exception
// handler (routes.cpp) turns it into {"error": message, "field": field or null}.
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

}  // namespace dilatancy::service
