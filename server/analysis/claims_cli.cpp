// dilatancy-claims: the paper's claims checked on a results file, from the command line (issue
// 31, the analysis room): the same code as GET /api/campaigns/{id}/report's claims, on rows that
// left the server — a campaign's results.json (scripts/campaign_archive.py), or GET /api/results'
// page ({"results": [...]}). Rows at γ0,eff = 0 are the unsheared controls and, as in the
// report, not points of the grid.
//
//   dilatancy-claims RESULTS.json [--z 2] [--min-seeds 3] [--summary]
//
// Prints the analysis JSON (paper_claims.hpp), or with --summary one line per claim. Exit 0;
// 2 on a bad line or an unreadable file, naming it; 1 on a row that is not a result.
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iostream>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_line.hpp"
#include "flag_values.hpp"
#include "paper_claims.hpp"

namespace {

namespace cl = dilatancy::command_line;
using dilatancy::service::ClaimResult;
using Json = nlohmann::json;

double number(const Json& row, const char* key) {
  const auto it = row.find(key);
  if (it == row.end() || it->is_null()) return std::numeric_limits<double>::quiet_NaN();
  if (!it->is_number()) throw std::runtime_error(std::string(key) + " is not a number: " + it->dump());
  return it->get<double>();
}

std::vector<ClaimResult> read_rows(const Json& file) {
  const Json& rows = file.is_object() && file.contains("results") ? file["results"] : file;
  if (!rows.is_array()) throw std::runtime_error("expected an array of result rows, or {\"results\": [...]}");
  std::vector<ClaimResult> out;
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Json& r = rows[i];
    try {
      if (!r.is_object()) throw std::runtime_error("not an object");
      ClaimResult c;
      c.job_id = r.contains("job_id") && r["job_id"].is_number_integer() ? r["job_id"].get<long long>() : 0;
      c.pressure = number(r, "pressure");
      c.gamma = number(r, "gamma");
      c.mu = number(r, "mu");
      c.seed = r.contains("seed") && r["seed"].is_number_integer() ? r["seed"].get<long long>() : 0;
      c.delta_phi = number(r, "delta_phi");
      c.delta_phi_err = number(r, "delta_phi_err");
      c.phi0 = number(r, "phi0");
      c.storage_modulus = number(r, "storage_modulus");
      c.stroboscopic_msd = number(r, "stroboscopic_msd");
      c.irreversible_fraction = number(r, "irreversible_fraction");
      if (c.gamma == 0) continue;  // a control
      out.push_back(c);
    } catch (const std::exception& e) {
      throw std::runtime_error("row " + std::to_string(i) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The paper's claims checked on a results file (the campaign report's claims, offline).",
               "dilatancy-claims");
  cl::configure(app, "dilatancy-claims RESULTS.json [--z Z] [--min-seeds K] [--summary]");
  std::string path;
  dilatancy::service::ClaimOptions options;
  bool summary = false;
  app.add_option("results", path, "a campaign's results.json, or GET /api/results' page")->required();
  cl::add_number(app, "--z", options.z, {.min = 0, .max = 100, .min_exclusive = true},
                 "significance: this many between-seed standard errors");
  cl::add_number(app, "--min-seeds", options.min_seeds, {.min = 2, .max = 1000000, .integer = true},
                 "a point with fewer seeds decides nothing");
  app.add_flag("--summary", summary, "one line per claim: its id, verdict and reason");
  try {
    const cl::Parsed parsed = cl::parse(app, argc, argv);
    if (parsed.help) {
      std::fputs(parsed.help_text.c_str(), stdout);
      return 0;
    }
  } catch (const cl::UsageError& e) {
    std::fprintf(stderr, "dilatancy-claims: %s\n", e.what());
    return 2;
  }
  std::ifstream in(path);
  if (!in) {
    std::fprintf(stderr, "dilatancy-claims: results: cannot read %s\n", path.c_str());
    return 2;
  }
  std::stringstream text;
  text << in.rdbuf();
  const Json file = Json::parse(text.str(), nullptr, false);
  if (file.is_discarded()) {
    std::fprintf(stderr, "dilatancy-claims: results: %s is not JSON\n", path.c_str());
    return 2;
  }
  try {
    const Json analysis = dilatancy::service::analyse_claims(read_rows(file), options);
    if (!summary) {
      std::cout << analysis.dump(1) << "\n";
      return 0;
    }
    for (const Json& c : analysis["claims"])
      std::cout << c["id"].get<int>() << " " << c["verdict"].get<std::string>() << ": "
                << c["reason"].get<std::string>() << "\n";
    return 0;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-claims: results: %s\n", e.what());
    return 1;
  }
}
