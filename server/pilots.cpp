// The service's Slurm pilots (API.md, "Slurm pilots"): the launcher (slurm/launcher.hpp)
// behind the /api/slurm routes, with the server's URL, token file and worker program.
#include <sys/stat.h>

#include <cstdio>
#include <fstream>

#include "api_error.hpp"
#include "dilatancy/errors.hpp"
#include "launcher.hpp"
#include "object_reader.hpp"
#include "service.hpp"

namespace dilatancy::service {

namespace {

[[noreturn]] void slurm_failed(const slurm::SlurmError& e, const std::string& id) {
  if (e.unknown_job()) throw ApiError(404, "Slurm knows no job " + id + " (finished pilots are forgotten after slurmctld's MinJobAge)", "id");
  throw ApiError(502, e.what());
}

}  // namespace

Json Service::submit_pilots(const Json& body) {
  const json::ObjectReader b(
      body, "", {"pilots", "concurrent", "time_limit", "partition", "account", "cpus_per_task", "server"});
  slurm::PilotSpec spec;
  spec.pilots = static_cast<int>(b.integer("pilots", 1, slurm::kMaxPilots));
  if (const auto concurrent = b.optional_integer("concurrent", 1, spec.pilots))
    spec.concurrent = static_cast<int>(*concurrent);
  const auto limit = b.optional_text("time_limit");
  if (!limit) throw InvalidParameter("time_limit", "is required: M, M:S, H:M:S, D-H, D-H:M or D-H:M:S");
  spec.time_limit = *limit;
  spec.cpus_per_task = static_cast<int>(b.optional_integer("cpus_per_task", 1, slurm::kMaxCpusPerTask).value_or(1));
  spec.partition = b.optional_text("partition");
  spec.account = b.optional_text("account");
  spec.server = b.optional_text("server").value_or(pilots_.public_url);
  spec.worker_bin = pilots_.worker_bin;
  spec.dir = pilots_.dir;
  slurm::validate(spec);  // before the token file is written
  if (!pilots_.token.empty()) {
    ::mkdir(spec.dir.c_str(), 0700);
    const std::string path = spec.dir + "/token";
    const std::string tmp = path + ".tmp";
    const mode_t old = ::umask(077);
    {
      std::ofstream f(tmp, std::ios::trunc);
      f << pilots_.token << "\n";
      f.flush();
    }
    ::umask(old);
    if (std::rename(tmp.c_str(), path.c_str()) != 0) throw ApiError(500, "cannot write the pilots' token file " + path);
    spec.token_file = path;
  }
  slurm::Submitted out;
  try {
    out = slurm::submit(spec);
  } catch (const slurm::SlurmError& e) {
    slurm_failed(e, "");
  }
  return {{"array_job_id", out.array_job_id},
          {"pilots", spec.pilots},
          {"concurrent", spec.concurrent.value_or(spec.pilots)},
          {"time_limit_s", slurm::parse_time_limit(spec.time_limit)},
          {"server", spec.server},
          {"script", out.script_path},
          {"url", "/api/slurm/pilots/" + out.array_job_id}};
}

Json Service::pilots(const std::string& id) {
  std::vector<slurm::PilotState> tasks;
  try {
    tasks = slurm::status(id);
  } catch (const slurm::SlurmError& e) {
    slurm_failed(e, id);
  }
  Json list = Json::array();
  Json counts = Json::object();
  for (const slurm::PilotState& p : tasks) {
    list.push_back({{"job_id", p.job_id}, {"state", p.state}, {"node", p.node}, {"run_time", p.run_time},
                    {"reason", p.reason}});
    counts[p.state] = counts.value(p.state, 0) + 1;
  }
  return {{"array_job_id", id}, {"tasks", list}, {"counts", counts}};
}

Json Service::cancel_pilots(const std::string& id) {
  try {
    slurm::cancel(id);
  } catch (const slurm::SlurmError& e) {
    slurm_failed(e, id);
  }
  return {{"array_job_id", id}, {"cancelled", true}};
}

}  // namespace dilatancy::service
