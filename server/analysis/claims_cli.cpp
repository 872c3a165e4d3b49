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
#include <cstdio>
#include <iostream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_line.hpp"
#include "flag_values.hpp"
#include "paper_claims.hpp"
#include "results_file.hpp"

namespace {

namespace cl = dilatancy::command_line;
namespace sv = dilatancy::service;
using Json = nlohmann::json;

// The sheared rows: those at γ0,eff = 0 are the unsheared controls, not points of the grid.
std::vector<sv::ClaimResult> claim_rows(const std::vector<sv::FileRow>& rows) {
  std::vector<sv::ClaimResult> out;
  for (const sv::FileRow& r : rows)
    if (r.gamma != 0) out.push_back(sv::claim_result(r.job_id, r.pressure, r.gamma, r.mu, r.seed, r.values));
  return out;
}

}  // namespace

int main(int argc, char** argv) {
  CLI::App app("The paper's claims checked on a results file (the campaign report's claims, offline).",
               "dilatancy-claims");
  cl::configure(app, "dilatancy-claims RESULTS.json [--z Z] [--min-seeds K] [--summary]");
  std::string path;
  sv::ClaimOptions options;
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
  try {
    const Json analysis = sv::analyse_claims(claim_rows(sv::read_results_file(path)), options);
    if (!summary) {
      std::cout << analysis.dump(1) << "\n";
      return 0;
    }
    for (const Json& c : analysis["claims"])
      std::cout << c["id"].get<int>() << " " << c["verdict"].get<std::string>() << ": "
                << c["reason"].get<std::string>() << "\n";
    return 0;
  } catch (const sv::UnreadableResults& e) {
    std::fprintf(stderr, "dilatancy-claims: %s\n", e.what());
    return 2;
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-claims: results: %s\n", e.what());
    return 1;
  }
}
