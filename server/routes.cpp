#include "routes.hpp"

#include <algorithm>
#include <atomic>
#include <charconv>
#include <chrono>
#include <filesystem>
#include <map>
#include <memory>
#include <regex>
#include <thread>
#include <vector>

#include "api_error.hpp"
#include "dilatancy/dump.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/params.hpp"
#include "engine_json.hpp"
#include "grid_axes.hpp"
#include "records_json.hpp"
#include "http_guard.hpp"
#include "job_state.hpp"
#include "object_reader.hpp"

namespace dilatancy::service {

namespace {

using httplib::Request;
using httplib::Response;

void send_json(Response& res, const Json& body, int status = 200) {
  res.status = status;
  res.set_content(body.dump(), "application/json");
}

void send_error(Response& res, int status, const std::string& message, const std::optional<std::string>& field) {
  Json body = {{"error", message}, {"field", field ? Json(*field) : Json(nullptr)}};
  send_json(res, body, status);
}

Id path_id(const Request& req, std::size_t group = 1) {
  const std::string& s = req.matches[group];
  Id id = 0;
  const auto [end, ec] = std::from_chars(s.data(), s.data() + s.size(), id);
  if (ec != std::errc() || end != s.data() + s.size()) throw ApiError(404, "no such id " + s, "id");
  return id;
}

Json body_json(const Request& req, std::size_t max_bytes = kMaxBodyBytes) {
  if (req.body.size() > max_bytes)
    throw ApiError(413, "request body over " + std::to_string(max_bytes >> 20) + " MiB", "body");
  if (req.body.empty()) throw InvalidParameter("body", "is empty; expected a JSON object");
  return json::parse(req.body, "body");
}

// Actions without parameters (cancel, retry): no body, or an empty JSON object. Anything else
// is refused before the action runs, so a garbled request changes nothing.
void no_body_fields(const Request& req) {
  if (req.body.empty()) return;
  const Json b = body_json(req);
  if (!b.is_object()) throw InvalidParameter("body", "must be empty or {}");
  json::ObjectReader(b, "", {});  // any key is unknown: the action takes none
}

// The query's parameters as an object of strings, each at most once.
Json query_object(const Request& req) {
  Json out = Json::object();
  for (const auto& [key, value] : req.params)
    if (!out.emplace(key, value).second) throw InvalidParameter(key, "given more than once");
  return out;
}

// Query parameters: only `allowed` ones (the JSON-object reader's rule), each at most once,
// their values read from text.
class Query {
 public:
  Query(const Request& req, std::initializer_list<std::string_view> allowed)
      : Query(req, std::vector<std::string>(allowed.begin(), allowed.end())) {}
  Query(const Request& req, const std::vector<std::string>& allowed)
      : params_(query_object(req)), reader_(params_, "", allowed, "", "query parameter") {}
  Query(const Query&) = delete;  // reader_ refers to params_
  Query& operator=(const Query&) = delete;
  bool has(const std::string& key) const { return reader_.has(key); }
  std::optional<std::string> text(const char* key) const { return reader_.optional_text(key); }
  std::optional<double> number(const char* key) const {
    auto t = text(key);
    if (!t) return std::nullopt;
    double v = 0;
    const auto [end, ec] = std::from_chars(t->data(), t->data() + t->size(), v);
    if (t->empty() || ec != std::errc() || end != t->data() + t->size() || !std::isfinite(v))
      throw InvalidParameter(key, "must be a finite number, got \"" + *t + "\"");
    return v;
  }
  std::optional<long long> integer(const char* key, long long lo, long long hi) const {
    auto t = text(key);
    if (!t) return std::nullopt;
    long long v = 0;
    const auto [end, ec] = std::from_chars(t->data(), t->data() + t->size(), v);
    if (t->empty() || ec != std::errc() || end != t->data() + t->size() || v < lo || v > hi)
      throw InvalidParameter(key, "must be an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) +
                                      "], got \"" + *t + "\"");
    return v;
  }

 private:
  Json params_;
  json::ObjectReader reader_;
};

// The result filters: the axes, a range of γ, the sweep; any other engine parameter by its
// key (within 1e-9, as the axes); the preset; the provenance, exact.
const std::vector<std::string>& result_filter_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k(kGridAxes.begin(), kGridAxes.end());
    k.insert(k.end(), {"gamma_min", "gamma_max", "sweep"});
    for (const ParamSpec& spec : protocol_param_specs())
      if (std::find(k.begin(), k.end(), spec.key) == k.end()) k.push_back(spec.key);
    k.push_back("preset");
    for (const char* p : kProvenanceKeys) k.push_back(p);
    return k;
  }();
  return keys;
}

std::vector<std::string> with_keys(std::vector<std::string> keys, std::initializer_list<const char*> more) {
  keys.insert(keys.end(), more.begin(), more.end());
  return keys;
}

ResultFilter result_filter(const Query& q) {
  ResultFilter f;
  f.pressure = q.number("pressure");
  f.mu = q.number("mu");
  f.gamma = q.number("gamma");
  f.gamma_min = q.number("gamma_min");
  f.gamma_max = q.number("gamma_max");
  if (auto s = q.integer("sweep", 1, std::numeric_limits<long long>::max())) f.sweep = *s;
  for (const ParamSpec& spec : protocol_param_specs()) {
    const std::string key = spec.key;
    if (is_grid_axis(key) || !q.has(key)) continue;
    // A choice by its name or value (?normal_law=hertz_material); anything else a number.
    f.params.push_back({key, spec.choices.empty() ? *q.number(spec.key) : param_value_from_text(spec, *q.text(spec.key))});
  }
  f.preset = q.text("preset");
  for (const char* p : kProvenanceKeys)
    if (auto v = q.text(p)) f.provenance.emplace_back(p, *v);
  return f;
}

// Which methods each path pattern answers, for 405 and its Allow header.
class RouteTable {
 public:
  RouteTable(httplib::Server& s, std::string token, bool private_reads)
      : server_(s), token_(std::move(token)), private_reads_(private_reads) {}

  // Reads are open to anyone who can reach the port, unless the server is private.
  void get(const std::string& pattern, httplib::Server::Handler h) {
    record(pattern, "GET");
    server_.Get(pattern, private_reads_ ? guarded(std::move(h)) : std::move(h));
  }
  // State-changing routes carry the token when there is one.
  void post(const std::string& pattern, httplib::Server::Handler h) {
    record(pattern, "POST");
    server_.Post(pattern, guarded(std::move(h)));
  }
  void patch(const std::string& pattern, httplib::Server::Handler h) {
    record(pattern, "PATCH");
    server_.Patch(pattern, guarded(std::move(h)));
  }

  const std::vector<InstalledRoute>& installed() const { return installed_; }

  void install_fallbacks() {
    // Compiled once here, not per request.
    std::vector<std::pair<std::regex, std::vector<std::string>>> table;
    for (const auto& [pattern, methods] : methods_) table.emplace_back(std::regex(pattern), methods);
    auto fallback = [table = std::move(table)](const Request& req, Response& res) {
      std::string allow;
      for (const auto& [pattern, methods] : table) {
        if (!std::regex_match(req.path, pattern)) continue;
        for (const auto& m : methods) allow += (allow.empty() ? "" : ", ") + m;
      }
      if (allow.empty()) return send_error(res, 404, "no route " + req.path, std::nullopt);
      res.set_header("Allow", allow);
      send_error(res, 405, req.method + " is not allowed on " + req.path + "; allowed: " + allow, std::nullopt);
    };
    server_.Get(".*", fallback);
    server_.Post(".*", fallback);
    server_.Put(".*", fallback);
    server_.Patch(".*", fallback);
    server_.Delete(".*", fallback);
    server_.Options(".*", fallback);
  }

 private:
  void record(const std::string& pattern, const char* method) {
    installed_.push_back({method, pattern});
    auto& m = methods_[pattern];
    m.push_back(method);
    if (std::string(method) == "GET") m.push_back("HEAD");
  }
  httplib::Server::Handler guarded(httplib::Server::Handler h) {
    if (token_.empty()) return h;
    return [h = std::move(h), expected = "Bearer " + token_](const Request& req, Response& res) {
      if (!same_secret(req.get_header_value("Authorization"), expected)) {
        res.set_header("WWW-Authenticate", "Bearer");
        return send_error(res, 401, "this server needs its token: Authorization: Bearer <token>",
                          "Authorization");
      }
      h(req, res);
    };
  }

  httplib::Server& server_;
  std::string token_;
  bool private_reads_;
  std::map<std::string, std::vector<std::string>> methods_;
  std::vector<InstalledRoute> installed_;
};

constexpr auto kStreamBatch = std::chrono::milliseconds(250);

bool is_worker_route(const std::string& path) { return path.rfind("/api/worker/", 0) == 0; }

// Open event streams, each holding a ticket while it lasts.
struct StreamCount {
  std::atomic<int> open{0};
};
struct StreamTicket {
  explicit StreamTicket(StreamCount& c) : count(c) { ++count.open; }
  ~StreamTicket() { --count.open; }
  StreamCount& count;
};

}  // namespace

bool same_secret(const std::string& given, const std::string& expected) {
  // Every byte of `expected` is looked at whatever `given` holds.
  unsigned char diff = given.size() == expected.size() ? 0 : 1;
  for (std::size_t i = 0; i < expected.size(); ++i) {
    const unsigned char g = i < given.size() ? static_cast<unsigned char>(given[i]) : 0;
    diff |= static_cast<unsigned char>(g ^ static_cast<unsigned char>(expected[i]));
  }
  volatile unsigned char sink = diff;
  return sink == 0;
}

std::vector<InstalledRoute> install_routes(httplib::Server& server, Service& service, EventHub& events,
                                           const RouteOptions& options) {
  server.set_payload_max_length(kMaxResultBytes);  // body_json holds the others to kMaxBodyBytes

  const int retry_after_s = options.retry_after_s;
  server.set_exception_handler([retry_after_s](const Request&, Response& res, std::exception_ptr ep) {
    try {
      std::rethrow_exception(ep);
    } catch (const ApiError& e) {
      // 503s are passing conditions (a full disk, a full server): say when to try again.
      if (e.status() == 503) res.set_header("Retry-After", std::to_string(retry_after_s));
      send_error(res, e.status(), e.what(), e.field());
    } catch (const InvalidParameter& e) {
      send_error(res, 400, e.what(), e.field());
    } catch (const std::exception& e) {
      send_error(res, 500, std::string("internal error: ") + e.what(), std::nullopt);
    } catch (...) {
      send_error(res, 500, "internal error", std::nullopt);
    }
  });
  // Errors httplib answers itself (413 for a body over the cap, 400 for a malformed request)
  // get the same JSON shape; those our handlers wrote keep their body.
  server.set_error_handler(httplib::Server::HandlerWithResponse([](const Request& req, Response& res) {
    if (!res.body.empty()) return httplib::Server::HandlerResponse::Unhandled;
    if (request_head_too_large()) {
      res.status = 431;
      send_error(res, 431, kHeadTooLarge, std::nullopt);
      return httplib::Server::HandlerResponse::Handled;
    }
    // httplib caps form-encoded bodies (curl -d's default type) at 8 KiB, whatever our cap.
    const bool form = req.get_header_value("Content-Type").rfind("application/x-www-form-urlencoded", 0) == 0;
    const std::string message =
        res.status != 413 ? "HTTP error " + std::to_string(res.status)
        : form ? std::string("form-encoded request bodies over 8 KiB are refused; send Content-Type: application/json")
               : "request body over " + std::to_string(kMaxResultBytes >> 20) + " MiB";
    send_error(res, res.status, message, res.status == 413 ? std::optional<std::string>("body") : std::nullopt);
    return httplib::Server::HandlerResponse::Handled;
  }));

  if (!options.web_dir.empty() && std::filesystem::is_directory(options.web_dir))
    server.set_mount_point("/", options.web_dir);
  // plotly.js from npm (installed by `npm ci` beside web/), never fetched from the internet.
  if (!options.plotly_dir.empty() && std::filesystem::is_directory(options.plotly_dir))
    server.set_mount_point("/vendor/plotly", options.plotly_dir, {{"Cache-Control", "max-age=86400"}});

  // Debian's cpp-httplib compresses with brotli whenever a client accepts it, and browsers
  // always do: 13 s for plotly.min.js (4.8 MB), 10 s for a 3 MB JSON page, against 0.4 s with
  // gzip. Offer gzip only. The request is not const: httplib hands its own object to this hook.
  server.set_pre_routing_handler([retry_after_s](const Request& req, Response& res) {
    // The last connections are kept for the workers, so a flood of other clients cannot
    // stop the queue (http_guard.hpp).
    if (serving_from_reserve() && !is_worker_route(req.path)) {
      res.set_header("Retry-After", std::to_string(retry_after_s));
      send_error(res, 503, "the server is near its connection limit (--max-connections); the rest is kept for workers",
                 std::nullopt);
      return httplib::Server::HandlerResponse::Handled;
    }
    auto& headers = const_cast<Request&>(req).headers;
    auto it = headers.find("Accept-Encoding");
    if (it != headers.end()) {
      const bool gzip = it->second.find("gzip") != std::string::npos;
      headers.erase(it);
      if (gzip) headers.emplace("Accept-Encoding", "gzip");
    }
    return httplib::Server::HandlerResponse::Unhandled;
  });

  RouteTable r(server, options.token, options.private_reads);
  Service* s = &service;
  auto streams = std::make_shared<StreamCount>();

  r.get("/api/health", [s, streams, options](const Request&, Response& res) {
    Json out = s->health();
    Json http = options.http_status ? options.http_status() : Json::object();
    http["streams"] = {{"open", streams->open.load()}, {"max", options.max_streams}};
    out["http"] = std::move(http);
    send_json(res, out);
  });
  r.get("/api/presets", [s](const Request&, Response& res) { send_json(res, s->presets()); });
  r.get("/api/result-fields", [](const Request&, Response& res) { send_json(res, result_fields_json()); });

  r.get("/api/sweeps", [s](const Request& req, Response& res) {
    const Query q(req, {"tag"});
    send_json(res, s->sweeps(q.text("tag")));
  });
  r.post("/api/sweeps", [s](const Request& req, Response& res) {
    Json out = s->submit_sweep(body_json(req));
    res.set_header("Location", out["url"].get<std::string>());
    send_json(res, out, 201);
  });
  r.get(R"(/api/sweeps/(\d+))", [s](const Request& req, Response& res) { send_json(res, s->sweep(path_id(req))); });
  r.patch(R"(/api/sweeps/(\d+))", [s](const Request& req, Response& res) {
    const Id id = path_id(req);
    send_json(res, s->update_sweep(id, body_json(req)));
  });
  r.post(R"(/api/sweeps/(\d+)/cancel)", [s](const Request& req, Response& res) {
    no_body_fields(req);
    send_json(res, s->cancel_sweep(path_id(req)));
  });
  r.post(R"(/api/sweeps/(\d+)/retry)", [s](const Request& req, Response& res) {
    no_body_fields(req);
    send_json(res, s->retry_sweep(path_id(req)));
  });
  r.get(R"(/api/sweeps/(\d+)/jobs)", [s](const Request& req, Response& res) {
    const Query q(req, {"state", "limit", "offset"});
    std::optional<JobState> state;
    if (const auto text = q.text("state")) {
      state = parse_job_state(*text);
      if (!state) throw InvalidParameter("state", "must be one of " + name_list(kJobStateNames));
    }
    const int limit = static_cast<int>(q.integer("limit", 1, 10000).value_or(100));
    const int offset = static_cast<int>(q.integer("offset", 0, 1000000000).value_or(0));
    send_json(res, s->sweep_jobs(path_id(req), state, limit, offset));
  });
  r.get(R"(/api/sweeps/(\d+)/refinement)", [s](const Request& req, Response& res) {
    Query(req, {});
    send_json(res, s->refinement(path_id(req)));
  });
  r.get(R"(/api/sweeps/(\d+)/study)", [s](const Request& req, Response& res) {
    Query(req, {});
    send_json(res, s->study(path_id(req)));
  });
  r.get(R"(/api/sweeps/(\d+)/study\.csv)", [s](const Request& req, Response& res) {
    Query(req, {});
    const Id id = path_id(req);
    res.set_content(s->study_csv(id), "text/csv");
    res.set_header("Content-Disposition", "attachment; filename=\"dilatancy-study-" + std::to_string(id) + ".csv\"");
  });
  r.get("/api/campaigns", [s](const Request& req, Response& res) {
    Query(req, {});
    send_json(res, s->campaigns());
  });
  r.post("/api/campaigns", [s](const Request& req, Response& res) {
    bool created = false;
    Json out = s->submit_campaign(body_json(req), &created);
    if (created) res.set_header("Location", out["url"].get<std::string>());
    send_json(res, out, created ? 201 : 200);
  });
  r.get(R"(/api/campaigns/(\d+))", [s](const Request& req, Response& res) {
    Query(req, {});
    send_json(res, s->campaign(path_id(req)));
  });
  r.get(R"(/api/campaigns/(\d+)/report)", [s](const Request& req, Response& res) {
    const Query q(req, {"phi0"});
    const std::string phi0 = q.text("phi0").value_or("relaxed");
    if (phi0 != "relaxed" && phi0 != "unsheared")
      throw InvalidParameter("phi0", "must be relaxed (the default) or unsheared, got \"" + phi0 + "\"");
    send_json(res, s->campaign_report(path_id(req), phi0));
  });
  r.get(R"(/api/jobs/(\d+))", [s](const Request& req, Response& res) { send_json(res, s->job(path_id(req))); });
  // ?format=json (the default: the stored JSON text, as is) | lammps | vtu, with part=disks (the
  // default) | contacts for the last two: the stored snapshot through the engine's writers
  // (dump.hpp), as `dilatancy-run --dump-format` writes them.
  r.get(R"(/api/jobs/(\d+)/snapshot)", [s](const Request& req, Response& res) {
    const Query q(req, {"format", "part"});
    const Id id = path_id(req);
    const std::string format = q.text("format").value_or("json");
    const auto parsed = parse_dump_format(format);
    if (!parsed) throw InvalidParameter("format", std::string("must be ") + kDumpFormats + ", got \"" + format + "\"");
    const std::optional<std::string> part = q.text("part");
    if (part && *parsed == DumpFormat::json)
      throw InvalidParameter("part", "only with format=lammps or format=vtu (the JSON holds both)");
    if (part && *part != "disks" && *part != "contacts")
      throw InvalidParameter("part", "must be disks (the default) or contacts, got \"" + *part + "\"");
    const bool contacts = part && *part == "contacts";
    std::string text = s->snapshot(id);
    if (*parsed == DumpFormat::json) return res.set_content(std::move(text), "application/json");
    Frame f;
    try {
      f = json::frame_from_json(json::parse(text, "snapshot"));
    } catch (const InvalidParameter& e) {
      throw ApiError(404, "job " + std::to_string(id) + "'s snapshot cannot be written as " + format + " (" +
                              e.what() + "); format=json serves it as stored", "format");
    }
    std::string out;
    const std::string name = "snapshot-" + std::to_string(id);
    std::string file;
    if (*parsed == DumpFormat::lammps) {
      contacts ? append_lammps_local(out, f) : append_lammps_atoms(out, f);
      file = name + (contacts ? ".lammps.local" : ".lammps");
    } else {
      out = contacts ? vtu_contacts(f) : vtu_disks(f);
      file = name + (contacts ? ".contacts.vtu" : ".vtu");
    }
    res.set_content(std::move(out), *parsed == DumpFormat::vtu ? "application/xml" : "text/plain");
    res.set_header("Content-Disposition", "attachment; filename=\"" + file + "\"");
  });
  r.get("/api/results/aggregate", [s](const Request& req, Response& res) {
    // Its groups average over seeds: no seed filter here.
    static const std::vector<std::string> keys = [] {
      std::vector<std::string> k = result_filter_keys();
      k.erase(std::remove(k.begin(), k.end(), "seed"), k.end());
      return k;
    }();
    const Query q(req, keys);
    send_json(res, s->aggregate_results(result_filter(q)));
  });

  r.get("/api/results", [s](const Request& req, Response& res) {
    const Query q(req, with_keys(result_filter_keys(), {"limit", "offset"}));
    const int limit = static_cast<int>(q.integer("limit", 1, 10000).value_or(100));
    const int offset = static_cast<int>(q.integer("offset", 0, 1000000000).value_or(0));
    send_json(res, s->results(result_filter(q), limit, offset));
  });
  r.get(R"(/api/results\.csv)", [s](const Request& req, Response& res) {
    const Query q(req, result_filter_keys());
    res.set_content(s->results_csv(result_filter(q)), "text/csv");
    res.set_header("Content-Disposition", "attachment; filename=\"dilatancy-results.csv\"");
  });

  // Server-sent events. A reader that comes back names the last event it saw (the
  // Last-Event-ID header EventSource sends, or ?last_event_id= for clients that cannot set
  // headers) and gets what it missed from the ring, or a "resync" event when that is gone.
  r.get("/api/events", [&events, streams, options](const Request& req, Response& res) {
    const Query q(req, {"last_event_id"});
    auto ticket = std::make_shared<StreamTicket>(*streams);  // counted before the check: no overshoot
    if (streams->open.load() > options.max_streams) {
      res.set_header("Retry-After", std::to_string(options.retry_after_s));
      return send_error(res, 503,
                        "the server has its " + std::to_string(options.max_streams) +
                            " event streams open (--max-streams); retry later with Last-Event-ID",
                        std::nullopt);
    }
    std::optional<std::string> last = q.text("last_event_id");
    if (!last && req.has_header("Last-Event-ID")) last = req.get_header_value("Last-Event-ID");
    bool missed = false;
    auto cursor = std::make_shared<std::uint64_t>(events.start(last, missed));
    auto first = std::make_shared<bool>(true);
    auto last_write = std::make_shared<std::chrono::steady_clock::time_point>();
    res.set_header("Cache-Control", "no-cache");
    res.set_chunked_content_provider("text/event-stream", [&events, cursor, first, missed, ticket, last_write](
                                                              std::size_t, httplib::DataSink& sink) {
      if (*first) {
        *first = false;
        std::string hello = "retry: 2000\n: dilatancy events\n\n";
        if (missed) hello += events.resync_event("the events since Last-Event-ID are no longer held", *cursor);
        return sink.write(hello.data(), hello.size());
      }
      // At most one write per stream every kStreamBatch: events in between go out together.
      // A busy queue publishes dozens of events a second; woken for each, a thousand streams
      // would take the CPU from the requests that matter (issue 15).
      std::this_thread::sleep_until(*last_write + kStreamBatch);
      const EventBatch batch = events.wait(*cursor, 15000);
      *last_write = std::chrono::steady_clock::now();
      if (events.closed()) {
        sink.done();
        return true;
      }
      if (batch.resync) {
        const std::string e = events.resync_event("this stream fell behind the event ring", *cursor);
        return sink.write(e.data(), e.size());
      }
      if (batch.events.empty()) {
        static const std::string keepalive = ": keep-alive\n\n";
        return sink.write(keepalive.data(), keepalive.size());
      }
      // One write for the batch: a thousand streams, each a syscall per event, were the CPU's.
      std::string out;
      for (const EventText& e : batch.events) out += *e;
      return sink.write(out.data(), out.size());
    });
  });

  // Worker routes.
  r.post("/api/worker/claim", [s](const Request& req, Response& res) {
    auto job = s->claim(body_json(req));
    if (!job) {
      res.status = 204;
      return;
    }
    send_json(res, *job);
  });
  r.post(R"(/api/worker/jobs/(\d+)/heartbeat)", [s](const Request& req, Response& res) {
    const Id id = path_id(req);
    send_json(res, s->heartbeat(id, body_json(req, kMaxResultBytes)));  // phi_cycles grows with the cycles
  });
  r.post(R"(/api/worker/jobs/(\d+)/result)", [s](const Request& req, Response& res) {
    const Id id = path_id(req);
    send_json(res, s->report_result(id, body_json(req, kMaxResultBytes)));
  });
  r.post(R"(/api/worker/jobs/(\d+)/failure)", [s](const Request& req, Response& res) {
    const Id id = path_id(req);
    send_json(res, s->report_failure(id, body_json(req)));
  });
  r.post(R"(/api/worker/jobs/(\d+)/release)", [s](const Request& req, Response& res) {
    const Id id = path_id(req);
    send_json(res, s->release(id, body_json(req)));
  });
  // Checkpoints (issue 16): the latest per job, base64 in JSON up; the file itself down.
  r.post(R"(/api/worker/jobs/(\d+)/checkpoint)", [s](const Request& req, Response& res) {
    const Id id = path_id(req);
    send_json(res, s->upload_checkpoint(id, body_json(req, kMaxResultBytes)));
  });
  r.get(R"(/api/worker/jobs/(\d+)/checkpoint)", [s](const Request& req, Response& res) {
    res.set_content(s->checkpoint_file(path_id(req)), "application/octet-stream");
  });

  // Offline batches: jobs leased to a file, results brought back (idempotent).
  r.post("/api/offline/export", [s](const Request& req, Response& res) {
    send_json(res, s->export_jobs(body_json(req)));
  });
  r.post("/api/offline/import", [s](const Request& req, Response& res) {
    send_json(res, s->import_results(body_json(req, kMaxResultBytes)));
  });

  // Pilot workers under Slurm.
  r.post("/api/slurm/pilots", [s](const Request& req, Response& res) {
    Json out = s->submit_pilots(body_json(req));
    res.set_header("Location", out["url"].get<std::string>());
    send_json(res, out, 201);
  });
  r.get(R"(/api/slurm/pilots/(\d+))", [s](const Request& req, Response& res) {
    send_json(res, s->pilots(req.matches[1]));
  });
  r.post(R"(/api/slurm/pilots/(\d+)/cancel)", [s](const Request& req, Response& res) {
    no_body_fields(req);
    send_json(res, s->cancel_pilots(req.matches[1]));
  });

  r.install_fallbacks();
  return r.installed();
}

}  // namespace dilatancy::service
