#include "dilatancy/checkpoint.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <bit>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <sstream>

#include "dilatancy/version.hpp"

namespace dilatancy {

namespace {

constexpr std::size_t kHeaderBytes = 32;

std::uint64_t fnv1a64(std::string_view bytes, std::uint64_t h = 0xcbf29ce484222325ULL) {
  for (unsigned char c : bytes) {
    h ^= c;
    h *= 0x100000001b3ULL;
  }
  return h;
}

std::string num(double v) {
  std::ostringstream s;
  s.precision(17);
  s << v;
  return s.str();
}

// Little-endian writer.
class Writer {
 public:
  void u8(std::uint8_t v) { out_.push_back(static_cast<char>(v)); }
  void u32(std::uint32_t v) {
    for (int k = 0; k < 4; ++k) out_.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  }
  void u64(std::uint64_t v) {
    for (int k = 0; k < 8; ++k) out_.push_back(static_cast<char>((v >> (8 * k)) & 0xff));
  }
  void i32(int v) { u32(static_cast<std::uint32_t>(v)); }
  void i64(long long v) { u64(static_cast<std::uint64_t>(v)); }
  void f64(double v) { u64(std::bit_cast<std::uint64_t>(v)); }
  void boolean(bool v) { u8(v ? 1 : 0); }
  void str(std::string_view v) {
    u32(static_cast<std::uint32_t>(v.size()));
    out_.append(v);
  }
  void f64s(const std::vector<double>& v) {
    u64(v.size());
    for (double x : v) f64(x);
  }
  void f64_items(const std::vector<double>& v) {
    for (double x : v) f64(x);
  }
  void u32s(const std::vector<std::uint32_t>& v) {
    u64(v.size());
    for (std::uint32_t x : v) u32(x);
  }
  std::string& bytes() { return out_; }

 private:
  std::string out_;
};

// Little-endian reader of the payload; every read is bounds-checked.
class Reader {
 public:
  explicit Reader(std::string_view b) : b_(b) {}
  std::uint8_t u8(const char* what) { return static_cast<std::uint8_t>(take(1, what)[0]); }
  std::uint32_t u32(const char* what) {
    const std::string_view s = take(4, what);
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) v |= static_cast<std::uint32_t>(static_cast<unsigned char>(s[k])) << (8 * k);
    return v;
  }
  std::uint64_t u64(const char* what) {
    const std::string_view s = take(8, what);
    std::uint64_t v = 0;
    for (int k = 0; k < 8; ++k) v |= static_cast<std::uint64_t>(static_cast<unsigned char>(s[k])) << (8 * k);
    return v;
  }
  int i32(const char* what) { return static_cast<int>(u32(what)); }
  long long i64(const char* what) { return static_cast<long long>(u64(what)); }
  double f64(const char* what) { return std::bit_cast<double>(u64(what)); }
  bool boolean(const char* what) {
    const std::uint8_t v = u8(what);
    if (v > 1) bad(std::string(what) + " is " + std::to_string(v) + ", not a boolean");
    return v == 1;
  }
  std::string str(const char* what) {
    const std::uint32_t n = u32(what);
    return std::string(take(n, what));
  }
  // A count of items of `item_bytes` each, refused if the rest of the payload cannot hold it.
  std::size_t count(const char* what, std::size_t item_bytes) {
    const std::uint64_t n = u64(what);
    if (n > (b_.size() - pos_) / item_bytes)
      bad(std::string(what) + ": " + std::to_string(n) + " items do not fit in the " +
          std::to_string(b_.size() - pos_) + " bytes left");
    return static_cast<std::size_t>(n);
  }
  std::vector<double> f64s(const char* what) {
    std::vector<double> v(count(what, 8));
    for (double& x : v) x = f64(what);
    return v;
  }
  std::vector<double> f64_items(std::size_t n, const char* what) {
    if (n > (b_.size() - pos_) / 8) bad(std::string(what) + ": truncated");
    std::vector<double> v(n);
    for (double& x : v) x = f64(what);
    return v;
  }
  std::vector<std::uint32_t> u32s(const char* what) {
    std::vector<std::uint32_t> v(count(what, 4));
    for (std::uint32_t& x : v) x = u32(what);
    return v;
  }
  std::size_t left() const { return b_.size() - pos_; }

  [[noreturn]] static void bad(const std::string& what) {
    throw CheckpointError("inconsistent payload: " + what);
  }

 private:
  std::string_view take(std::size_t n, const char* what) {
    if (n > b_.size() - pos_) bad(std::string("truncated in ") + what);
    const std::string_view s = b_.substr(pos_, n);
    pos_ += n;
    return s;
  }
  std::string_view b_;
  std::size_t pos_ = 0;
};

void write_params(Writer& w, const ProtocolParams& p) {
  const auto specs = protocol_param_specs();
  w.u32(static_cast<std::uint32_t>(specs.size()));
  for (const ParamSpec& s : specs) {
    w.str(s.key);
    w.f64(s.get(p));
  }
}

ProtocolParams read_params(Reader& r) {
  const std::uint32_t n = r.u32("params");
  const auto specs = protocol_param_specs();
  if (n != specs.size())
    Reader::bad("params: " + std::to_string(n) + " parameters, this engine has " + std::to_string(specs.size()));
  ProtocolParams p;
  for (const ParamSpec& s : specs) {
    const std::string key = r.str("params");
    if (key != s.key) Reader::bad("params: key '" + key + "' where '" + s.key + "' belongs");
    const double v = r.f64("params");
    if (!std::isfinite(v)) Reader::bad("params: " + key + " is not finite");
    s.set(p, v);
    if (s.get(p) != v) Reader::bad("params: " + key + " = " + num(v) + " does not fit its type");
  }
  return p;
}

const std::vector<double>* particle_arrays(const Particles& p, int k) {
  const std::vector<double>* arrays[] = {&p.x,   &p.y,      &p.vx,       &p.vy,          &p.spin,       &p.ux,
                                         &p.uy,  &p.radius, &p.inv_mass, &p.inv_inertia, &p.x_at_build, &p.y_at_build};
  return arrays[k];
}
constexpr int kParticleArrays = 12;

void write_state(Writer& w, const State& s) {
  w.u64(s.n_bulk);
  w.f64(s.time);
  w.i64(s.step);
  w.f64(s.box.lx);
  w.f64(s.box.ly);
  w.boolean(s.box.periodic_y);
  const Walls& wl = s.walls;
  w.boolean(wl.present);
  w.i32(wl.disks_per_wall);
  for (double v : {wl.diameter, wl.mass, wl.damping, wl.y_bottom, wl.y_top, wl.v_bottom, wl.v_top,
                   wl.x_shift_bottom, wl.x_shift_top, wl.vx_bottom, wl.vx_top})
    w.f64(v);
  w.f64s(wl.base_x);
  for (double v : {wl.fx_bottom, wl.fy_bottom, wl.fx_top, wl.fy_top}) w.f64(v);
  const Particles& p = s.particles;
  w.u64(p.size());
  for (int k = 0; k < kParticleArrays; ++k) w.f64_items(*particle_arrays(p, k));
  for (const ForceRow& f : p.force)
    for (double v : {f.fx_first, f.fy_first, f.ft_first, f.unused_first, f.fx_second, f.fy_second,
                     f.ft_second, f.unused_second})
      w.f64(v);
  w.u32s(p.tag);
  const PairList& pl = s.pairs;
  w.f64(pl.skin);
  w.i64(pl.builds);
  w.boolean(pl.sort_spatially);
  w.u32s(pl.first);
  w.u32s(pl.second);
  w.f64s(pl.history);
  w.u32s(pl.begin);
}

State read_state(Reader& r) {
  State s;
  s.n_bulk = static_cast<std::size_t>(r.u64("state.n_bulk"));
  s.time = r.f64("state.time");
  s.step = r.i64("state.step");
  s.box.lx = r.f64("box.lx");
  s.box.ly = r.f64("box.ly");
  s.box.periodic_y = r.boolean("box.periodic_y");
  Walls& wl = s.walls;
  wl.present = r.boolean("walls.present");
  wl.disks_per_wall = r.i32("walls.disks_per_wall");
  for (double* v : {&wl.diameter, &wl.mass, &wl.damping, &wl.y_bottom, &wl.y_top, &wl.v_bottom, &wl.v_top,
                    &wl.x_shift_bottom, &wl.x_shift_top, &wl.vx_bottom, &wl.vx_top})
    *v = r.f64("walls");
  wl.base_x = r.f64s("walls.base_x");
  for (double* v : {&wl.fx_bottom, &wl.fy_bottom, &wl.fx_top, &wl.fy_top}) *v = r.f64("walls");
  const std::size_t n = r.count("particles", kParticleArrays * 8 + sizeof(ForceRow));
  Particles& p = s.particles;
  p.resize(n);
  std::vector<double>* arrays[] = {&p.x,   &p.y,      &p.vx,       &p.vy,          &p.spin,       &p.ux,
                                   &p.uy,  &p.radius, &p.inv_mass, &p.inv_inertia, &p.x_at_build, &p.y_at_build};
  for (auto* a : arrays) *a = r.f64_items(n, "particles");
  for (ForceRow& f : p.force)
    for (double* v : {&f.fx_first, &f.fy_first, &f.ft_first, &f.unused_first, &f.fx_second, &f.fy_second,
                      &f.ft_second, &f.unused_second})
      *v = r.f64("particles.force");
  p.tag = r.u32s("particles.tag");
  if (!p.tag.empty() && p.tag.size() != n) Reader::bad("particles.tag: " + std::to_string(p.tag.size()) + " tags for " + std::to_string(n) + " particles");
  // The hot rows are a copy of the flat arrays (the stepper refreshes them at every run's start).
  for (std::size_t i = 0; i < n; ++i)
    p.hot[i] = HotRow{p.x[i], p.y[i], p.ux[i], p.uy[i], p.radius[i], p.spin[i], p.x_at_build[i], p.y_at_build[i]};
  PairList& pl = s.pairs;
  pl.skin = r.f64("pairs.skin");
  pl.builds = r.i64("pairs.builds");
  pl.sort_spatially = r.boolean("pairs.sort_spatially");
  pl.first = r.u32s("pairs.first");
  pl.second = r.u32s("pairs.second");
  pl.history = r.f64s("pairs.history");
  pl.begin = r.u32s("pairs.begin");

  // What the stepper relies on, so that a payload that passed the checksum but describes no
  // state (another writer's bug) is refused rather than read out of bounds.
  if (s.n_bulk > n) Reader::bad("n_bulk " + std::to_string(s.n_bulk) + " exceeds the " + std::to_string(n) + " particles");
  if (wl.present) {
    if (wl.disks_per_wall < 1 || wl.base_x.size() != static_cast<std::size_t>(wl.disks_per_wall) ||
        n != s.n_bulk + 2 * static_cast<std::size_t>(wl.disks_per_wall))
      Reader::bad("the walls' disks do not match the particle count");
  } else if (n != s.n_bulk) {
    Reader::bad("particles beyond the bulk without walls");
  }
  if (pl.second.size() != pl.first.size() || pl.history.size() != pl.first.size())
    Reader::bad("the pair list's arrays differ in length");
  for (std::size_t k = 0; k < pl.first.size(); ++k)
    if (pl.first[k] >= n || pl.second[k] >= n) Reader::bad("pair " + std::to_string(k) + " names a particle beyond the list");
  if (!pl.begin.empty()) {
    if (pl.begin.size() != n + 1 || pl.begin.back() != pl.first.size())
      Reader::bad("the pair list's index does not match its pairs");
    for (std::size_t i = 0; i < n; ++i)
      if (pl.begin[i] > pl.begin[i + 1]) Reader::bad("the pair list's index decreases");
  }
  return s;
}

void write_cursor(Writer& w, const ProtocolCursor& c) {
  w.u32(static_cast<std::uint32_t>(c.phase));
  w.i32(c.growth.increments_done);
  w.f64(c.relaxation.phi_prev);
  w.i64(c.shear.samples_done);
  w.i64(c.shear.steps_done);
  w.f64(c.progress_fraction);
  w.f64(c.shear.time_origin);
  w.f64s(c.shear.fit_t);
  w.f64s(c.shear.fit_stress);
  w.f64s(c.phi_cycles);
  w.f64s(c.shear.strobe.x);  // format 2: the stroboscopic reference
  w.f64s(c.shear.strobe.y);
  w.f64(c.shear.strobe.lx);
  w.f64(c.shear.strobe.y_bottom);
  w.f64(c.shear.strobe.height);
}

ProtocolCursor read_cursor(Reader& r) {
  ProtocolCursor c;
  const std::uint32_t phase = r.u32("cursor.phase");
  if (phase > 2) Reader::bad("cursor.phase " + std::to_string(phase) + " is no phase");
  c.phase = static_cast<ProtocolCursor::Phase>(phase);
  c.growth.increments_done = r.i32("cursor.growth.increments_done");
  c.relaxation.phi_prev = r.f64("cursor.relaxation.phi_prev");
  c.shear.samples_done = r.i64("cursor.shear.samples_done");
  c.shear.steps_done = r.i64("cursor.shear.steps_done");
  c.progress_fraction = r.f64("cursor.progress_fraction");
  c.shear.time_origin = r.f64("cursor.shear.time_origin");
  c.shear.fit_t = r.f64s("cursor.shear.fit_t");
  c.shear.fit_stress = r.f64s("cursor.shear.fit_stress");
  c.phi_cycles = r.f64s("cursor.phi_cycles");
  c.shear.strobe.x = r.f64s("cursor.shear.strobe.x");
  c.shear.strobe.y = r.f64s("cursor.shear.strobe.y");
  c.shear.strobe.lx = r.f64("cursor.shear.strobe.lx");
  c.shear.strobe.y_bottom = r.f64("cursor.shear.strobe.y_bottom");
  c.shear.strobe.height = r.f64("cursor.shear.strobe.height");
  if (c.shear.strobe.x.size() != c.shear.strobe.y.size()) Reader::bad("cursor: strobe.x and strobe.y differ in length");
  if (c.growth.increments_done < 0 || c.growth.increments_done > 100) Reader::bad("cursor.growth.increments_done out of range");
  if (c.shear.samples_done < 0 || c.shear.steps_done < 0) Reader::bad("cursor: negative counts");
  if (c.shear.fit_t.size() != c.shear.fit_stress.size()) Reader::bad("cursor: fit_t and fit_stress differ in length");
  return c;
}

std::vector<std::vector<double>*> series_arrays(Series& s) {
  return {&s.time,   &s.strain,       &s.phi,          &s.pressure_top,    &s.pressure_bottom,
          &s.shear_stress, &s.coordination, &s.sliding_fraction, &s.kinetic_energy};
}

void write_result(Writer& w, const ProtocolResult& r) {
  w.f64(r.l0);
  w.i32(r.wall_disks);
  w.i64(r.relaxation.steps);
  w.boolean(r.relaxation.converged);
  w.f64(r.relaxation.phi0);
  w.f64(r.relaxation.pressure_top);
  w.f64(r.relaxation.pressure_bottom);
  w.f64(r.relaxation.kinetic_energy);
  w.f64(r.phi0);
  w.f64s(r.transient_phi_cycles);
  w.f64s(r.phi_cycles);
  for (const std::vector<double>* v :
       {&r.series.time, &r.series.strain, &r.series.phi, &r.series.pressure_top, &r.series.pressure_bottom,
        &r.series.shear_stress, &r.series.coordination, &r.series.sliding_fraction, &r.series.kinetic_energy})
    w.f64s(*v);
  w.f64s(r.stroboscopic_msd_cycles);  // format 2
  w.f64s(r.irreversible_fraction_cycles);
}

ProtocolResult read_result(Reader& r) {
  ProtocolResult res;
  res.l0 = r.f64("result.l0");
  res.wall_disks = r.i32("result.wall_disks");
  res.relaxation.steps = r.i64("relaxation.steps");
  res.relaxation.converged = r.boolean("relaxation.converged");
  res.relaxation.phi0 = r.f64("relaxation.phi0");
  res.relaxation.pressure_top = r.f64("relaxation.pressure_top");
  res.relaxation.pressure_bottom = r.f64("relaxation.pressure_bottom");
  res.relaxation.kinetic_energy = r.f64("relaxation.kinetic_energy");
  res.phi0 = r.f64("result.phi0");
  res.transient_phi_cycles = r.f64s("result.transient_phi_cycles");
  res.phi_cycles = r.f64s("result.phi_cycles");
  const auto arrays = series_arrays(res.series);
  for (std::vector<double>* v : arrays) *v = r.f64s("result.series");
  for (std::vector<double>* v : arrays)
    if (v->size() != res.series.time.size()) Reader::bad("result.series: the series differ in length");
  res.stroboscopic_msd_cycles = r.f64s("result.stroboscopic_msd_cycles");
  res.irreversible_fraction_cycles = r.f64s("result.irreversible_fraction_cycles");
  if (res.stroboscopic_msd_cycles.size() != res.irreversible_fraction_cycles.size() ||
      res.stroboscopic_msd_cycles.size() > res.phi_cycles.size())
    Reader::bad("result: the stroboscopic cycles do not match the measured ones");
  return res;
}

std::string errno_text() { return std::strerror(errno); }

}  // namespace

const char* phase_name(ProtocolCursor::Phase phase) {
  switch (phase) {
    case ProtocolCursor::Phase::growth:
      return "growth";
    case ProtocolCursor::Phase::relaxation:
      return "relaxation";
    default:
      return "shear";
  }
}

std::string base64_encode(std::string_view bytes) {
  static const char* kAlphabet = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((bytes.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < bytes.size(); i += 3) {
    const std::uint32_t v = (static_cast<unsigned char>(bytes[i]) << 16) |
                            (static_cast<unsigned char>(bytes[i + 1]) << 8) | static_cast<unsigned char>(bytes[i + 2]);
    for (int k = 3; k >= 0; --k) out.push_back(kAlphabet[(v >> (6 * k)) & 63]);
  }
  if (i < bytes.size()) {
    std::uint32_t v = static_cast<unsigned char>(bytes[i]) << 16;
    if (i + 1 < bytes.size()) v |= static_cast<unsigned char>(bytes[i + 1]) << 8;
    out.push_back(kAlphabet[(v >> 18) & 63]);
    out.push_back(kAlphabet[(v >> 12) & 63]);
    out.push_back(i + 1 < bytes.size() ? kAlphabet[(v >> 6) & 63] : '=');
    out.push_back('=');
  }
  return out;
}

std::string base64_decode(std::string_view text) {
  if (text.size() % 4 != 0) throw CheckpointError("not base64: its length " + std::to_string(text.size()) + " is not a multiple of 4");
  auto value = [](char c) -> int {
    if (c >= 'A' && c <= 'Z') return c - 'A';
    if (c >= 'a' && c <= 'z') return c - 'a' + 26;
    if (c >= '0' && c <= '9') return c - '0' + 52;
    if (c == '+') return 62;
    if (c == '/') return 63;
    return -1;
  };
  std::string out;
  out.reserve(text.size() / 4 * 3);
  for (std::size_t i = 0; i < text.size(); i += 4) {
    const bool last = i + 4 == text.size();
    const int pad = last ? (text[i + 3] == '=') + (text[i + 2] == '=' && text[i + 3] == '=') : 0;
    std::uint32_t v = 0;
    for (int k = 0; k < 4; ++k) {
      const int d = k >= 4 - pad ? 0 : value(text[i + k]);
      if (d < 0) throw CheckpointError("not base64: character " + std::to_string(i + k) + " is outside its alphabet");
      v = (v << 6) | static_cast<std::uint32_t>(d);
    }
    out.push_back(static_cast<char>((v >> 16) & 0xff));
    if (pad < 2) out.push_back(static_cast<char>((v >> 8) & 0xff));
    if (pad < 1) out.push_back(static_cast<char>(v & 0xff));
  }
  return out;
}

std::string ProtocolCheckpoint::where() const {
  char b[160];
  switch (cursor.phase) {
    case ProtocolCursor::Phase::growth:
      std::snprintf(b, sizeof b, "growth, increment %d of 100, step %lld", cursor.growth.increments_done, state.step);
      break;
    case ProtocolCursor::Phase::relaxation:
      std::snprintf(b, sizeof b, "relaxation, %lld steps in, step %lld", result.relaxation.steps, state.step);
      break;
    default: {
      const double cycle = static_cast<double>(cursor.shear.samples_done) / std::max(1, params.samples_per_cycle);
      std::snprintf(b, sizeof b, "shear, cycle %.4g of %d, step %lld", cycle,
                    params.transient_cycles + params.measured_cycles, state.step);
    }
  }
  return b;
}

std::string encode_checkpoint(const ProtocolCheckpoint& c) {
  Writer w;
  w.str(c.engine_version);
  w.str(c.git_commit);
  w.str(c.build_type);
  w.str(c.pair_loop);
  w.f64(c.wall_time_s);
  write_params(w, c.params);
  write_cursor(w, c.cursor);
  write_result(w, c.result);
  write_state(w, c.state);
  const std::string& payload = w.bytes();

  Writer h;
  h.bytes().append(kCheckpointMagic, sizeof kCheckpointMagic);
  h.u32(kCheckpointFormatVersion);
  h.u32(0);
  h.u64(payload.size());
  const std::uint64_t sum = fnv1a64(payload, fnv1a64(h.bytes()));
  h.u64(sum);
  std::string out = std::move(h.bytes());
  out += payload;
  return out;
}

ProtocolCheckpoint decode_checkpoint(std::string_view bytes) {
  if (bytes.size() < sizeof kCheckpointMagic ||
      std::memcmp(bytes.data(), kCheckpointMagic, sizeof kCheckpointMagic) != 0)
    throw CheckpointError("not a dilatancy checkpoint (no \"DILCKPT\" magic at its start)");
  if (bytes.size() < kHeaderBytes)
    throw CheckpointError("truncated: " + std::to_string(bytes.size()) + " bytes, shorter than the " +
                          std::to_string(kHeaderBytes) + "-byte header");
  Reader head(bytes.substr(8, kHeaderBytes - 8));
  const std::uint32_t version = head.u32("header");
  const std::uint32_t reserved = head.u32("header");
  const std::uint64_t length = head.u64("header");
  const std::uint64_t sum = head.u64("header");
  if (version != kCheckpointFormatVersion)
    throw CheckpointError("checkpoint format version " + std::to_string(version) + "; this engine reads version " +
                          std::to_string(kCheckpointFormatVersion));
  const std::uint64_t have = bytes.size() - kHeaderBytes;
  if (length > have)
    throw CheckpointError("truncated: the header announces " + std::to_string(length) + " payload bytes, the file has " +
                          std::to_string(have));
  if (length < have)
    throw CheckpointError("damaged: the header announces " + std::to_string(length) + " payload bytes, the file has " +
                          std::to_string(have) + " (bytes after its end, or a damaged header)");
  const std::string_view payload = bytes.substr(kHeaderBytes);
  const std::uint64_t actual = fnv1a64(payload, fnv1a64(bytes.substr(0, 24)));
  if (actual != sum || reserved != 0) {
    char b[128];
    std::snprintf(b, sizeof b, "checksum mismatch: FNV-1a 64 %016llx, the header says %016llx (the file is damaged)",
                  static_cast<unsigned long long>(actual), static_cast<unsigned long long>(sum));
    throw CheckpointError(b);
  }
  Reader r(payload);
  ProtocolCheckpoint c;
  c.engine_version = r.str("engine.version");
  c.git_commit = r.str("engine.git_commit");
  c.build_type = r.str("engine.build_type");
  c.pair_loop = r.str("engine.pair_loop");
  c.wall_time_s = r.f64("wall_time_s");
  c.params = read_params(r);
  c.cursor = read_cursor(r);
  c.result = read_result(r);
  c.result.params = c.params;
  c.state = read_state(r);
  if (r.left() != 0) Reader::bad(std::to_string(r.left()) + " bytes left over after the state");
  return c;
}

void check_resumable(const ProtocolCheckpoint& c, const ProtocolParams& params, std::string* note) {
  const BuildInfo& b = build_info();
  if (c.engine_version != b.version)
    throw CheckpointError("made by engine version " + c.engine_version + "; this is engine version " + b.version +
                          " (a checkpoint continues only the engine version that wrote it)");
  for (const ParamSpec& s : protocol_param_specs()) {
    const double there = s.get(c.params), here = s.get(params);
    if (there != here)
      throw CheckpointError(std::string("made with other parameters: ") + s.key + " = " + num(there) +
                            " in the checkpoint, " + num(here) + " in this run");
  }
  if (c.state.n_bulk != static_cast<std::size_t>(params.n) || !c.state.walls.present)
    throw CheckpointError("its state does not belong to a protocol run of n = " + std::to_string(params.n));
  const std::size_t samples = static_cast<std::size_t>(c.cursor.shear.samples_done);
  if (!c.cursor.shear.strobe.x.empty() && c.cursor.shear.strobe.x.size() != c.state.n_bulk)
    throw CheckpointError("inconsistent payload: a stroboscopic reference of " +
                          std::to_string(c.cursor.shear.strobe.x.size()) + " disks for n = " + std::to_string(params.n));
  if (c.result.series.time.size() != samples)
    throw CheckpointError("inconsistent payload: " + std::to_string(c.result.series.time.size()) + " samples for " +
                          std::to_string(samples) + " shear samples done");
  if (note) {
    note->clear();
    const std::string loop = pair_loop_in_use();
    if (c.git_commit != b.git_commit || c.pair_loop != loop || c.build_type != b.build_type)
      *note = "the checkpoint was written by git " + c.git_commit + " (" + c.build_type + ", pair loop " +
              c.pair_loop + "), this is git " + b.git_commit + " (" + b.build_type + ", pair loop " + loop +
              "): the same engine version, so it is resumed, but the result need not be bit-identical to an "
              "uninterrupted run";
  }
}

ProtocolCheckpoint read_checkpoint_file(const std::string& path) {
  std::FILE* f = std::fopen(path.c_str(), "rb");
  if (!f) throw CheckpointError("cannot open '" + path + "': " + errno_text());
  std::string bytes;
  char buf[1 << 16];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f)) > 0) bytes.append(buf, got);
  const bool failed = std::ferror(f);
  const std::string err = errno_text();
  std::fclose(f);
  if (failed) throw CheckpointError("cannot read '" + path + "': " + err);
  return decode_checkpoint(bytes);
}

void write_file_atomically(const std::string& path, std::string_view bytes) {
  const std::string tmp = path + ".tmp";
  const auto fail = [&](const std::string& what) {
    const std::string err = errno_text();
    throw std::runtime_error(what + ": " + err);
  };
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC | O_CLOEXEC, 0644);
  if (fd < 0) fail("cannot write '" + tmp + "'");
  std::size_t done = 0;
  while (done < bytes.size()) {
    const ssize_t n = ::write(fd, bytes.data() + done, bytes.size() - done);
    if (n < 0 && errno == EINTR) continue;
    if (n <= 0) {
      const int e = errno;
      ::close(fd);
      ::unlink(tmp.c_str());
      errno = e;
      fail("cannot write '" + tmp + "'");
    }
    done += static_cast<std::size_t>(n);
  }
  if (::fsync(fd) != 0) {
    const int e = errno;
    ::close(fd);
    ::unlink(tmp.c_str());
    errno = e;
    fail("cannot fsync '" + tmp + "'");
  }
  if (::close(fd) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    errno = e;
    fail("cannot close '" + tmp + "'");
  }
  if (std::rename(tmp.c_str(), path.c_str()) != 0) {
    const int e = errno;
    ::unlink(tmp.c_str());
    errno = e;
    fail("cannot rename '" + tmp + "' to '" + path + "'");
  }
  // The rename is durable once the directory is on disk.
  const std::size_t slash = path.find_last_of('/');
  const std::string dir = slash == std::string::npos ? "." : (slash == 0 ? "/" : path.substr(0, slash));
  const int dfd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dfd >= 0) {
    ::fsync(dfd);
    ::close(dfd);
  }
}

}  // namespace dilatancy
