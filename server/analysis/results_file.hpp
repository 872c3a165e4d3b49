#pragma once
// A results file as the analysis room's command-line tools read it (dilatancy-claims,
// dilatancy-refine): a campaign's results.json (scripts/campaign_archive.py) or a page of
// GET /api/results ({"results": [...]}). Each row's point, seed and measured values (by the
// table of result fields: a number, or null or absent for none).
#include <cstdint>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "dilatancy/result_fields.hpp"

namespace dilatancy::service {

struct FileRow {
  std::int64_t job_id = 0;  // 0 when the row names none
  double pressure = 0, gamma = 0, mu = 0;
  std::int64_t seed = 0;
  ResultValues values;
  std::optional<double> cpu_time_s;
};

// A file that cannot be read or is not JSON (the tools exit 2 on it).
struct UnreadableResults : std::runtime_error {
  using std::runtime_error::runtime_error;
};

// Throws UnreadableResults naming the file ("results: cannot read …", "… is not JSON"), and
// std::runtime_error naming the row at fault ("row 3: pressure is not a number: …").
std::vector<FileRow> read_results_file(const std::string& path);

}  // namespace dilatancy::service
