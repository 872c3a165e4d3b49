#include "results_file.hpp"

#include <cmath>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include <nlohmann/json.hpp>

namespace dilatancy::service {

namespace {

using Json = nlohmann::json;

std::optional<double> number(const Json& row, const char* key) {
  const auto it = row.find(key);
  if (it == row.end() || it->is_null()) return std::nullopt;
  if (!it->is_number()) throw std::runtime_error(std::string(key) + " is not a number: " + it->dump());
  return it->get<double>();
}

double coordinate(const Json& row, const char* key) {
  const auto v = number(row, key);
  if (!v || !std::isfinite(*v)) throw std::runtime_error(std::string(key) + " is required: a finite number");
  return *v;
}

std::int64_t whole(const Json& row, const char* key) {
  const auto it = row.find(key);
  return it != row.end() && it->is_number_integer() ? it->get<std::int64_t>() : 0;
}

}  // namespace

std::vector<FileRow> read_results_file(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw UnreadableResults("results: cannot read " + path);
  std::stringstream text;
  text << in.rdbuf();
  const Json file = Json::parse(text.str(), nullptr, false);
  if (file.is_discarded()) throw UnreadableResults("results: " + path + " is not JSON");
  const Json& rows = file.is_object() && file.contains("results") ? file["results"] : file;
  if (!rows.is_array()) throw std::runtime_error("results: expected an array of result rows, or {\"results\": [...]}");
  std::vector<FileRow> out;
  out.reserve(rows.size());
  for (std::size_t i = 0; i < rows.size(); ++i) {
    const Json& r = rows[i];
    try {
      if (!r.is_object()) throw std::runtime_error("not an object");
      FileRow row;
      row.job_id = whole(r, "job_id");
      row.pressure = coordinate(r, "pressure");
      row.gamma = coordinate(r, "gamma");
      row.mu = coordinate(r, "mu");
      row.seed = whole(r, "seed");
      for (std::size_t f = 0; f < kResultFieldCount; ++f) row.values[f] = number(r, kResultFields[f].name);
      row.cpu_time_s = number(r, "cpu_time_s");
      out.push_back(row);
    } catch (const std::exception& e) {
      throw std::runtime_error("row " + std::to_string(i) + ": " + e.what());
    }
  }
  return out;
}

}  // namespace dilatancy::service
