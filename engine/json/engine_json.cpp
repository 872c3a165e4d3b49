#include "engine_json.hpp"

#include <charconv>
#include <cmath>
#include <initializer_list>
#include <limits>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include <nlohmann/json.hpp>

#include "dilatancy/contacts.hpp"
#include "dilatancy/dump.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/observables.hpp"
#include "dilatancy/result_fields.hpp"
#include "dilatancy/version.hpp"
#include "object_reader.hpp"

namespace dilatancy::json {

using Json = nlohmann::json;

namespace {

// ---------------------------------------------------------------------------------------------
// Parsing: a DOM builder on nlohmann's SAX interface, so that limits and duplicate keys are
// checked while reading (the default parser keeps the last of duplicate keys silently).

// nlohmann's message without its "[json.exception.parse_error.101] " tag, cut short (its
// "last read" may quote a whole string) and ASCII only (it may quote broken UTF-8).
std::string parse_message(const nlohmann::json::exception& ex) {
  std::string what = ex.what();
  const auto tag_end = what.find("] ");
  if (what.rfind("[json.exception.", 0) == 0 && tag_end != std::string::npos)
    what = what.substr(tag_end + 2);
  if (what.size() > 200) what = what.substr(0, 200) + "...";
  for (char& c : what)
    if (static_cast<unsigned char>(c) < 0x20 || static_cast<unsigned char>(c) >= 0x7f) c = '?';
  // Out-of-range numbers (ids 4xx) are well-formed JSON that a double cannot hold.
  return ex.id >= 400 && ex.id < 500 ? what : "not valid JSON: " + what;
}

class StrictBuilder final : public nlohmann::json_sax<Json> {
 public:
  explicit StrictBuilder(std::string_view field) : field_(field) {}
  Json take() { return std::move(root_); }

  bool null() override { return put(Json(nullptr)); }
  bool boolean(bool v) override { return put(Json(v)); }
  bool number_integer(number_integer_t v) override { return put(Json(v)); }
  bool number_unsigned(number_unsigned_t v) override { return put(Json(v)); }
  bool number_float(number_float_t v, const string_t& text) override {
    // nlohmann 3.11 already refuses 1e999 (out_of_range 406, via parse_error); this keeps any
    // non-finite double out should another version hand one over.
    if (!std::isfinite(v)) fail(path(), "number " + text + " is out of the range of a double");
    return put(Json(v));
  }
  bool string(string_t& v) override { return put(Json(std::move(v))); }
  bool binary(binary_t& v) override { return put(Json::binary(std::move(v))); }
  bool start_object(std::size_t) override { return open(Json::object()); }
  bool start_array(std::size_t) override { return open(Json::array()); }
  bool end_object() override { return close(); }
  bool end_array() override { return close(); }
  bool key(string_t& k) override {
    Frame& top = frames_.back();
    top.key = std::move(k);
    if (top.node->contains(top.key)) fail(path(), "duplicate key");
    return true;
  }
  bool parse_error(std::size_t, const std::string&, const nlohmann::json::exception& ex) override {
    throw InvalidParameter(field_, parse_message(ex));
  }

 private:
  struct Frame {
    Json* node;
    std::string key;  // objects: the key of the value being read
  };

  bool put(Json v) {
    slot() = std::move(v);
    return true;
  }
  bool open(Json container) {
    if (frames_.size() >= static_cast<std::size_t>(kMaxDepth))
      fail("", "nested deeper than " + std::to_string(kMaxDepth) + " levels");
    Json& s = slot();
    s = std::move(container);
    frames_.push_back({&s, {}});
    return true;
  }
  bool close() {
    frames_.pop_back();
    return true;
  }
  // Where the next value goes. Frames point at containers only; a container is not modified
  // while one of its children is open, so the pointers stay valid.
  Json& slot() {
    if (frames_.empty()) return root_;
    Frame& top = frames_.back();
    if (top.node->is_array()) {
      top.node->push_back(nullptr);
      return top.node->back();
    }
    return (*top.node)[top.key];
  }
  // Dotted path of the value being read, e.g. "particles[2].x".
  std::string path() const {
    std::string out;
    for (std::size_t k = 0; k < frames_.size(); ++k) {
      const Json& node = *frames_[k].node;
      if (node.is_object()) {
        out += (out.empty() ? "" : ".") + frames_[k].key;
      } else {
        // An enclosing array's open child is its last element; the top array's next is new.
        const std::size_t index = node.size() - (k + 1 < frames_.size() ? 1 : 0);
        // Appended piecewise: "[" + to_string(…) trips a false -Wrestrict in GCC 12.
        out += '[';
        out += std::to_string(index);
        out += ']';
      }
    }
    return out;
  }
  [[noreturn]] void fail(const std::string& at, const std::string& message) const {
    throw InvalidParameter(at.empty() ? field_ : at, message);
  }

  std::string field_;
  Json root_;
  std::vector<Frame> frames_;
};

// ---------------------------------------------------------------------------------------------
// Reading values strictly, with the dotted path in every error.

double as_number(const Json& v, const std::string& path) {
  if (!v.is_number()) throw InvalidParameter(path, "must be a number, got " + describe_value(v));
  return v.get<double>();
}

// Counts (steps, sample_every) are integers; their ranges are prepare_scene's to check, but the
// conversion to long long must not overflow.
long long as_count(const Json& v, const std::string& path) {
  const double d = as_number(v, path);
  if (d != std::floor(d) || std::fabs(d) > 1e18)
    throw InvalidParameter(path, "must be a whole number, got " + v.dump());
  return static_cast<long long>(d);
}

// Scene objects: unknown keys refused, "scene" naming the top.
ObjectReader scene_object(const Json& j, std::string path, std::initializer_list<std::string_view> known) {
  return ObjectReader(j, std::move(path), known, "scene");
}

// An optional number read into `out`, which keeps its default when the key is absent.
void read(const ObjectReader& f, std::string_view key, double& out) { out = f.optional_number(key).value_or(out); }

DiskSpec disk_from_json(const Json& j, const std::string& path) {
  const ObjectReader f = scene_object(j, path, {"x", "y", "vx", "vy", "spin", "diameter"});
  DiskSpec d;
  d.x = f.number("x");
  d.y = f.number("y");
  d.diameter = f.number("diameter");
  read(f, "vx", d.vx);
  read(f, "vy", d.vy);
  read(f, "spin", d.spin);
  return d;
}

WallsSpec walls_from_json(const Json& j) {
  const ObjectReader f = scene_object(j, "walls", {"diameter", "y_bottom", "y_top", "damping", "pressure"});
  WallsSpec w;
  read(f, "diameter", w.diameter);
  w.y_bottom = f.number("y_bottom");
  w.y_top = f.number("y_top");
  read(f, "damping", w.damping);
  if (f.has("pressure")) w.pressure = f.number("pressure");
  return w;
}

// InvalidParameter's what() is "field: message"; this is the message alone.
std::string message_of(const InvalidParameter& e) {
  const std::string what = e.what();
  return what.substr(std::min(what.size(), e.field().size() + 2));
}

// ---------------------------------------------------------------------------------------------
// Writing.

Json number(double v) { return std::isfinite(v) ? Json(v) : Json(nullptr); }

Json numbers(const std::vector<double>& v) {
  Json out = Json::array();
  for (double x : v) out.push_back(number(x));
  return out;
}

}  // namespace

Json parse(std::string_view text, std::string_view field) {
  if (text.size() > kMaxTextBytes)
    throw InvalidParameter(std::string(field), "larger than " + std::to_string(kMaxTextBytes >> 20) + " MiB");
  StrictBuilder builder(field);
  Json::sax_parse(text, &builder);
  return builder.take();
}

ProtocolParams protocol_params_from_json(const Json& j) {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> k;
    for (const ParamSpec& spec : protocol_param_specs()) k.emplace_back(spec.key);
    return k;
  }();
  const ObjectReader f(j, "", keys, "protocol");
  ProtocolParams p;
  for (const auto& item : j.items()) {
    const ParamSpec& spec = *find_param(item.key());  // known: the reader checked
    const bool named = item.value().is_string() && !spec.choices.empty();
    set_param(p, item.key(), named ? choice_value(spec, item.value().get<std::string>()) : f.number(item.key()));
  }
  validate(p);
  return p;
}

Json to_json(const ProtocolParams& p) {
  Json out = Json::object();
  for (const ParamSpec& spec : protocol_param_specs()) {
    const double v = spec.get(p);
    out[spec.key] = spec.integer ? Json(static_cast<long long>(v)) : number(v);
  }
  return out;
}

Scene scene_from_json(const Json& j) {
  const ObjectReader top = scene_object(j, "", {"description", "box", "particles", "contact", "walls", "shear",
                                                "gravity", "dt", "steps", "sample_every", "skin"});
  top.optional_text("description");
  Scene sc;
  const bool has_walls = top.has("walls");

  const ObjectReader box = scene_object(top.required("box"), "box", {"lx", "ly"});
  sc.lx = box.number("lx");
  if (has_walls) {
    if (box.has("ly"))
      throw InvalidParameter("box.ly", "must be left out with walls (walls.y_bottom and "
                                       "walls.y_top set the height)");
  } else {
    sc.ly = as_number(box.required("ly", "is required without walls (the box is periodic in y)"),
                      "box.ly");
  }

  const Json& particles = top.required("particles");
  if (!particles.is_array())
    throw InvalidParameter("particles", "must be an array of disks, got " + describe_value(particles));
  sc.particles.reserve(particles.size());
  for (std::size_t i = 0; i < particles.size(); ++i)
    sc.particles.push_back(disk_from_json(particles[i], "particles[" + std::to_string(i) + "]"));

  if (top.has("contact")) {
    const ObjectReader c = scene_object(j.at("contact"), "contact",
                                        {"mu", "kt", "xi_n", "xi_t", "normal_law", "youngs_modulus", "poisson_ratio",
                                         "hertz_damping", "hertz_x_gamma"});
    read(c, "mu", sc.contact.mu);
    read(c, "kt", sc.contact.kt);
    read(c, "xi_n", sc.contact.xi_n);
    read(c, "xi_t", sc.contact.xi_t);
    // The law by name (laws.hpp): Hertz pairs with Mindlin's friction and reads its own
    // coefficients; the linear spring's kt, xi_n and xi_t are then refused, not ignored.
    if (const auto law = c.optional_text("normal_law")) {
      try {
        sc.contact.normal_law = static_cast<NormalLaw>(choice_value(*find_param("normal_law"), *law));
      } catch (const InvalidParameter& e) {
        const std::string what = e.what();
        throw InvalidParameter(c.field("normal_law"), what.substr(what.find(": ") + 2));
      }
      if (sc.contact.normal_law == NormalLaw::hertz_material) sc.contact.tangential_law = TangentialLaw::mindlin;
    }
    const bool hertz = sc.contact.normal_law == NormalLaw::hertz_material;
    for (const char* key : {"kt", "xi_n", "xi_t"})
      if (hertz && c.has(key))
        throw InvalidParameter(c.field(key), "is the linear spring's; hertz_material takes youngs_modulus, "
                                             "poisson_ratio, hertz_damping and hertz_x_gamma");
    for (const char* key : {"youngs_modulus", "poisson_ratio", "hertz_damping", "hertz_x_gamma"})
      if (!hertz && c.has(key))
        throw InvalidParameter(c.field(key), "is hertz_material's: give \"normal_law\": \"hertz_material\"");
    read(c, "youngs_modulus", sc.contact.hertz.youngs_modulus);
    read(c, "poisson_ratio", sc.contact.hertz.poisson_ratio);
    read(c, "hertz_damping", sc.contact.hertz.damping);
    read(c, "hertz_x_gamma", sc.contact.hertz.x_gamma);
  }
  if (has_walls) sc.walls = walls_from_json(j.at("walls"));
  if (top.has("shear")) {
    const ObjectReader s = scene_object(j.at("shear"), "shear", {"gamma", "frequency"});
    read(s, "gamma", sc.gamma);
    read(s, "frequency", sc.frequency);
  }
  if (top.has("gravity")) {
    const Json& g = j.at("gravity");
    if (!g.is_array() || g.size() != 2)
      throw InvalidParameter("gravity", "must be an array of two numbers [gx, gy], got " + g.dump());
    sc.gravity_x = as_number(g[0], "gravity[0]");
    sc.gravity_y = as_number(g[1], "gravity[1]");
  }
  read(top, "dt", sc.dt);
  sc.steps = as_count(top.required("steps"), "steps");
  if (const Json* every = top.find("sample_every")) sc.sample_every = as_count(*every, "sample_every");
  read(top, "skin", sc.skin);

  prepare_scene(sc);  // every range and consistency check, once, while the file is at hand
  return sc;
}

SceneFile scene_file_from_json(const Json& j) {
  if (!j.is_object() || !j.contains("protocol")) return scene_from_json(j);
  const ObjectReader top = scene_object(j, "", {"protocol", "description"});
  top.optional_text("description");
  try {
    return protocol_params_from_json(j.at("protocol"));
  } catch (const InvalidParameter& e) {
    if (e.field() == "protocol") throw;
    throw InvalidParameter("protocol." + e.field(), message_of(e));
  }
}

Json engine_json() {
  const BuildInfo& b = build_info();
  return {{"version", b.version}, {"git_commit", b.git_commit}, {"build_type", b.build_type}};
}

Json to_json(const ProtocolResult& r) {
  const Series& s = r.series;
  const Relaxation& rx = r.relaxation;
  Json out = Json::object();
  out["kind"] = "protocol";
  for (const ResultField& f : kResultFields) out[f.name] = number(f.get(r));  // the measured quantities
  out["phi_cycles"] = numbers(r.phi_cycles);
  out["transient_phi_cycles"] = numbers(r.transient_phi_cycles);
  out["stroboscopic_msd_cycles"] = numbers(r.stroboscopic_msd_cycles);
  out["irreversible_fraction_cycles"] = numbers(r.irreversible_fraction_cycles);
  out["params"] = to_json(r.params);
  out["l0"] = number(r.l0);
  out["wall_disks"] = r.wall_disks;
  out["effects"] = describe(r.shear_effects);
  out["threads"] = r.threads;  // the shear's threads (RunControl::threads; fewer for a small N)
  out["relaxation"] = {{"steps", rx.steps},
                       {"converged", rx.converged},
                       {"phi0", number(rx.phi0)},
                       {"pressure_top", number(rx.pressure_top)},
                       {"pressure_bottom", number(rx.pressure_bottom)},
                       {"kinetic_energy", number(rx.kinetic_energy)}};
  out["series"] = {{"time", numbers(s.time)},
                   {"strain", numbers(s.strain)},
                   {"phi", numbers(s.phi)},
                   {"pressure_top", numbers(s.pressure_top)},
                   {"pressure_bottom", numbers(s.pressure_bottom)},
                   {"shear_stress", numbers(s.shear_stress)},
                   {"coordination", numbers(s.coordination)},
                   {"sliding_fraction", numbers(s.sliding_fraction)},
                   {"kinetic_energy", numbers(s.kinetic_energy)}};
  out["steps"] = r.steps;
  out["wall_time_s"] = number(r.wall_time_s);
  out["engine"] = engine_json();
  return out;
}

const std::vector<std::string>& protocol_result_keys() {
  static const std::vector<std::string> keys = [] {
    std::vector<std::string> out;
    const Json written = to_json(ProtocolResult{});  // kept alive: items() refers to it
    for (const auto& item : written.items()) out.push_back(item.key());
    return out;
  }();
  return keys;
}

Json to_json(const SceneResult& r) {
  Json samples = Json::array();
  for (const SceneSample& m : r.samples) {
    samples.push_back({{"step", m.step},
                       {"time", number(m.time)},
                       {"phi", number(m.phi)},
                       {"kinetic_energy", number(m.kinetic_energy)},
                       {"elastic_energy", number(m.elastic_energy)},
                       {"momentum_x", number(m.momentum_x)},
                       {"momentum_y", number(m.momentum_y)},
                       {"contacts", m.contacts},
                       {"sliding", m.sliding},
                       {"pressure_top", number(m.pressure_top)},
                       {"pressure_bottom", number(m.pressure_bottom)},
                       {"shear_stress", number(m.shear_stress)}});
  }
  const State& s = r.final.state;
  Json final_state = {{"time", number(s.time)},
                      {"step", s.step},
                      {"phi", number(area_fraction(s))},
                      {"kinetic_energy", number(kinetic_energy(s))},
                      {"n_bulk", s.n_bulk}};
  if (s.walls.present) {
    final_state["y_bottom"] = number(s.walls.y_bottom);
    final_state["y_top"] = number(s.walls.y_top);
  }
  Json out = Json::object();
  out["kind"] = "scene";
  out["samples"] = std::move(samples);
  out["final"] = std::move(final_state);
  out["effects"] = describe(r.final.effects);
  out["wall_time_s"] = number(r.wall_time_s);
  out["engine"] = engine_json();
  return out;
}

Json dump_json(const Frame& f) {
  const std::size_t nb = f.count(DiskKind::bulk);
  const std::size_t nw = f.walls ? f.count(DiskKind::bottom_wall) : 0;
  // The disks [from, to) of the frame as columns; with_diameter for the bulk (wall disks have
  // the walls' diameter).
  auto columns = [&](std::size_t from, std::size_t to, bool with_diameter) {
    Json id = Json::array(), x = Json::array(), y = Json::array(), vx = Json::array(), vy = Json::array(),
         omega = Json::array(), d = Json::array(), fx = Json::array(), fy = Json::array(), tq = Json::array();
    for (std::size_t k = from; k < to; ++k) {
      const FrameDisk& q = f.disks[k];
      id.push_back(q.id);
      x.push_back(number(q.x));
      y.push_back(number(q.y));
      vx.push_back(number(q.vx));
      vy.push_back(number(q.vy));
      omega.push_back(number(q.omega));
      d.push_back(number(q.diameter));
      fx.push_back(number(q.fx));
      fy.push_back(number(q.fy));
      tq.push_back(number(q.torque));
    }
    Json out = {{"id", std::move(id)}, {"x", std::move(x)},   {"y", std::move(y)},   {"vx", std::move(vx)},
                {"vy", std::move(vy)}, {"omega", std::move(omega)}, {"fx", std::move(fx)}, {"fy", std::move(fy)},
                {"torque", std::move(tq)}};
    if (with_diameter) out["diameter"] = std::move(d);
    return out;
  };
  Json out = Json::object();
  out["step"] = f.step;
  out["time"] = number(f.time);
  out["box"] = {{"lx", number(f.lx)}, {"ly", number(f.ly)}, {"periodic_y", f.periodic_y}};
  out["particles"] = columns(0, nb, true);
  if (f.walls) {
    out["walls"] = {{"diameter", number(f.wall_diameter)},
                    {"y_bottom", number(f.y_bottom)},
                    {"y_top", number(f.y_top)},
                    {"bottom", columns(nb, nb + nw, false)},
                    {"top", columns(nb + nw, f.disks.size(), false)}};
  }
  Json contacts = Json::array();
  for (const FrameContact& c : f.contacts) {
    Json item = {{"i", c.i},
                 {"j", c.j},
                 {"normal", number(c.normal)},
                 {"tangential", number(c.tangential)},
                 {"sliding", c.sliding},
                 {"wall", c.j >= nb}};
    if (c.j >= nb) {
      const std::size_t w = c.j - nb;
      item["row"] = w < nw ? "bottom" : "top";
      item["k"] = w % nw;
    }
    contacts.push_back(std::move(item));
  }
  out["contacts"] = std::move(contacts);
  return out;
}

Json dump_json(const State& s, const EffectSet& e, const StepSettings& settings) {
  return dump_json(capture_frame(s, e, settings));
}

namespace {

// Reading a dump back (frame_from_json) through the one strict reader (object_reader.hpp): each
// object's keys are those dump_json writes, a key it does not is refused naming it; each
// missing or mistyped value an InvalidParameter naming its path.
constexpr const char* kMissing = "missing (a dump written before it was kept?)";

// path[k], appended piecewise: "[" + to_string(…) trips a false -Wrestrict in GCC 12.
std::string at_index(std::string path, std::size_t k) {
  path += '[';
  path += std::to_string(k);
  path += ']';
  return path;
}

double dump_number(const Json& v, const std::string& path) {
  if (v.is_null()) return std::numeric_limits<double>::quiet_NaN();  // written for non-finite
  if (!v.is_number()) throw InvalidParameter(path, "must be a number or null");
  return v.get<double>();
}

double dump_number(const ObjectReader& r, const char* key) { return dump_number(r.required(key, kMissing), r.field(key)); }

bool dump_boolean(const ObjectReader& r, const char* key) {
  const Json& v = r.required(key, kMissing);
  if (!v.is_boolean()) throw InvalidParameter(r.field(key), "must be true or false");
  return v.get<bool>();
}

std::uint64_t dump_index(const Json& v, const std::string& path, std::uint64_t limit) {
  if (!v.is_number_unsigned()) throw InvalidParameter(path, "must be a non-negative integer");
  const std::uint64_t k = v.get<std::uint64_t>();
  if (k >= limit) throw InvalidParameter(path, "must be below " + std::to_string(limit) + ", got " + std::to_string(k));
  return k;
}

// Columns of one group of disks (particles, walls.bottom, walls.top), appended to f.disks.
void read_columns(const Json& obj, const std::string& path, DiskKind kind, const double* wall_diameter,
                  Frame& f) {
  const ObjectReader r =
      wall_diameter ? ObjectReader(obj, path, {"id", "x", "y", "vx", "vy", "omega", "fx", "fy", "torque"}, "snapshot")
                    : ObjectReader(obj, path, {"id", "x", "y", "vx", "vy", "omega", "diameter", "fx", "fy", "torque"},
                                   "snapshot");
  const Json& ids = r.required("id", kMissing);
  if (!ids.is_array()) throw InvalidParameter(r.field("id"), "must be an array");
  const std::size_t n = ids.size(), first = f.disks.size();
  auto column = [&](const char* key) -> const Json& {
    const Json& c = r.required(key, kMissing);
    if (!c.is_array() || c.size() != n)
      throw InvalidParameter(r.field(key), "must be an array as long as " + r.field("id") + " (" + std::to_string(n) + ")");
    return c;
  };
  f.disks.resize(first + n);
  for (std::size_t k = 0; k < n; ++k) {
    FrameDisk& d = f.disks[first + k];
    d.kind = kind;
    if (!ids[k].is_number_unsigned() || ids[k].get<std::uint64_t>() == 0)
      throw InvalidParameter(at_index(r.field("id"), k), "must be a positive integer");
    d.id = ids[k].get<std::uint64_t>();
  }
  const std::pair<const char*, double FrameDisk::*> fields[] = {
      {"x", &FrameDisk::x},         {"y", &FrameDisk::y},   {"vx", &FrameDisk::vx},
      {"vy", &FrameDisk::vy},       {"omega", &FrameDisk::omega}, {"fx", &FrameDisk::fx},
      {"fy", &FrameDisk::fy},       {"torque", &FrameDisk::torque}};
  for (const auto& [key, field] : fields) {
    const Json& c = column(key);
    for (std::size_t k = 0; k < n; ++k)
      f.disks[first + k].*field = dump_number(c[k], at_index(r.field(key), k));
  }
  if (wall_diameter) {
    for (std::size_t k = 0; k < n; ++k) f.disks[first + k].diameter = *wall_diameter;
  } else {
    const Json& c = column("diameter");
    for (std::size_t k = 0; k < n; ++k)
      f.disks[first + k].diameter = dump_number(c[k], at_index(r.field("diameter"), k));
  }
}

}  // namespace

Frame frame_from_json(const Json& j) {
  const ObjectReader top(j, "", {"step", "time", "box", "particles", "walls", "contacts"}, "snapshot");
  Frame f;
  const Json& step = top.required("step", kMissing);
  if (!step.is_number_integer()) throw InvalidParameter("step", "must be an integer");
  f.step = step.get<long long>();
  f.time = dump_number(top, "time");
  const ObjectReader box(top.required("box", kMissing), "box", {"lx", "ly", "periodic_y"}, "snapshot");
  f.lx = dump_number(box, "lx");
  f.ly = dump_number(box, "ly");
  f.periodic_y = dump_boolean(box, "periodic_y");
  read_columns(top.required("particles", kMissing), "particles", DiskKind::bulk, nullptr, f);
  const std::size_t nb = f.disks.size();
  std::size_t nw = 0;
  if (const Json* w = top.find("walls"); w && !w->is_null()) {
    const ObjectReader walls(*w, "walls", {"diameter", "y_bottom", "y_top", "bottom", "top"}, "snapshot");
    f.walls = true;
    f.wall_diameter = dump_number(walls, "diameter");
    f.y_bottom = dump_number(walls, "y_bottom");
    f.y_top = dump_number(walls, "y_top");
    read_columns(walls.required("bottom", kMissing), "walls.bottom", DiskKind::bottom_wall, &f.wall_diameter, f);
    nw = f.disks.size() - nb;
    read_columns(walls.required("top", kMissing), "walls.top", DiskKind::top_wall, &f.wall_diameter, f);
    if (f.disks.size() - nb - nw != nw)
      throw InvalidParameter("walls.top.id", "must be as long as walls.bottom.id (" + std::to_string(nw) + ")");
  }
  const Json& contacts = top.required("contacts", kMissing);
  if (!contacts.is_array()) throw InvalidParameter("contacts", "must be an array");
  f.contacts.reserve(contacts.size());
  for (std::size_t k = 0; k < contacts.size(); ++k) {
    const std::string at = at_index("contacts", k);
    // "wall", "row" and "k" say where a wall contact's j lies; j says it already.
    const ObjectReader c(contacts[k], at, {"i", "j", "normal", "tangential", "sliding", "wall", "row", "k"}, "snapshot");
    FrameContact fc;
    fc.i = static_cast<std::uint32_t>(dump_index(c.required("i", kMissing), c.field("i"), f.disks.size()));
    fc.j = static_cast<std::uint32_t>(dump_index(c.required("j", kMissing), c.field("j"), f.disks.size()));
    fc.normal = dump_number(c, "normal");
    fc.tangential = dump_number(c, "tangential");
    fc.sliding = dump_boolean(c, "sliding");
    f.contacts.push_back(fc);
  }
  return f;
}

Json error_json(const std::exception& e) {
  Json out = {{"error", e.what()}};
  if (const auto* ip = dynamic_cast<const InvalidParameter*>(&e)) {
    out["kind"] = "invalid_parameter";
    out["field"] = ip->field().empty() ? Json(nullptr) : Json(ip->field());
  } else if (const auto* un = dynamic_cast<const UnstableRun*>(&e)) {
    out["kind"] = "unstable";
    out["step"] = un->step();
  } else if (dynamic_cast<const Cancelled*>(&e)) {
    out["kind"] = "cancelled";
  } else {
    out["kind"] = "error";
  }
  return out;
}

}  // namespace dilatancy::json
