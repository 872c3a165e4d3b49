#pragma once
// A result as the store keeps it (ResultRecord), read strictly from a worker's report or from an
// imported results file; the same checks for both doors.
#include <string>

#include <nlohmann/json.hpp>

#include "store.hpp"

namespace dilatancy::service {

// `at` prefixes the fields named in errors ("" for a worker, "results[3]." for an import).
// The result's engine version must be the server's (ApiError 409).
ResultRecord result_row_of(const Store::JobIdentity& job, const nlohmann::json& result,
                        const nlohmann::json& provenance, const nlohmann::json* snapshot,
                        const std::string& worker_id, const std::string& at);

}  // namespace dilatancy::service
