#pragma once
// A worker's part played through the store alone (no service, so no planning, no events): every
// queued job claimed and answered with the result `fill` makes of its point (the store tests:
// test_refinement_store, test_result_fields).
#include <nlohmann/json.hpp>

#include "store.hpp"

namespace dilatancy::testing {

// fill(row) sets the measured values and result_json of a row whose point (pressure, gamma,
// mu, seed) is the job's; the provenance is "test". Returns the jobs answered.
template <class Fill>
int answer_queue(service::Store& store, Fill fill) {
  int n = 0;
  service::ClaimRequest worker;
  worker.worker_id = "w";
  worker.host = "host";
  while (const auto claim = store.claim(worker, 30, 1e9)) {
    const auto params = nlohmann::json::parse(claim->params_json);
    service::ResultRecord row;
    row.pressure = params["pressure"];
    row.gamma = params["gamma"];
    row.mu = params["mu"];
    row.seed = params["seed"];
    row.result_json = "{}";
    row.engine_version = row.git_commit = row.build_type = row.host = row.worker_id = "test";
    row.cpu_time_s = 1;
    fill(row);
    bool duplicate = false, found = false;
    store.store_result(claim->job_id, row, 1e9, &duplicate, &found);
    ++n;
  }
  return n;
}

}  // namespace dilatancy::testing
