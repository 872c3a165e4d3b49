// A Frame captured from the state (dump.hpp), and what every dump writer shares.
#include <charconv>
#include <cmath>

#include "dilatancy/contacts.hpp"
#include "dilatancy/dump.hpp"

namespace dilatancy {

namespace {

// Into [0, length): v − L floor(v/L) can round up to L itself for a tiny negative v.
double wrap(double v, double length) {
  const double w = v - length * std::floor(v / length);
  return w >= length ? w - length : w;
}

}  // namespace

const char* kind_name(DiskKind k) {
  switch (k) {
    case DiskKind::bulk: return "bulk";
    case DiskKind::bottom_wall: return "bottom_wall";
    case DiskKind::top_wall: return "top_wall";
  }
  return "bulk";
}

std::size_t Frame::count(DiskKind k) const {
  std::size_t n = 0;
  for (const FrameDisk& d : disks) n += d.kind == k ? 1 : 0;
  return n;
}

double Frame::y_lo() const { return walls ? y_bottom - wall_diameter / 2 : 0.0; }
double Frame::y_hi() const { return walls ? y_top + wall_diameter / 2 : ly; }

Frame capture_frame(const State& s, const EffectSet& e, const StepSettings& settings) {
  const auto& p = s.particles;
  const std::size_t n = s.n_total(), nb = s.n_bulk;
  const std::size_t nw = s.walls.present ? static_cast<std::size_t>(s.walls.disks_per_wall) : 0;
  Frame f;
  f.step = s.step;
  f.time = s.time;
  f.lx = s.box.lx;
  f.periodic_y = s.box.periodic_y;
  f.walls = s.walls.present;
  // With walls the box's height is the walls' current separation (they may have moved).
  f.ly = s.walls.present ? s.walls.y_top - s.walls.y_bottom : s.box.ly;
  if (f.walls) {
    f.wall_diameter = s.walls.diameter;
    f.y_bottom = s.walls.y_bottom;
    f.y_top = s.walls.y_top;
  }
  f.disks.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    FrameDisk& d = f.disks[i];
    d.id = 1 + static_cast<std::uint64_t>(p.tag.size() == n ? p.tag[i] : i);
    d.kind = i < nb ? DiskKind::bulk : (i < nb + nw ? DiskKind::bottom_wall : DiskKind::top_wall);
    d.x = wrap(p.x[i], s.box.lx);
    d.y = s.box.periodic_y ? wrap(p.y[i], s.box.ly) : p.y[i];
    d.vx = p.ux[i];
    d.vy = p.uy[i];
    d.omega = i < nb ? p.spin[i] : 0.0;
    d.diameter = 2 * p.radius[i];
  }
  std::vector<double> ft_sum(n, 0.0);
  for (const ContactForce& c : contact_forces(s, e, settings)) {
    f.contacts.push_back({c.i, c.j, c.normal, c.tangential, c.sliding});
    // The force on i is f_n n + f_t t, on j its opposite; both get the torque −(d/2) f_t.
    const double dx0 = p.x[c.i] - p.x[c.j];
    double dx = dx0 - s.box.lx * std::nearbyint(dx0 / s.box.lx);
    double dy = p.y[c.i] - p.y[c.j];
    if (s.box.periodic_y) dy -= s.box.ly * std::nearbyint(dy / s.box.ly);
    const double r = std::sqrt(dx * dx + dy * dy);
    const double nx = dx / r, ny = dy / r;
    const double fx = c.normal * nx - c.tangential * ny, fy = c.normal * ny + c.tangential * nx;
    FrameDisk &a = f.disks[c.i], &b = f.disks[c.j];
    a.fx += fx;
    a.fy += fy;
    b.fx -= fx;
    b.fy -= fy;
    ft_sum[c.i] += c.tangential;
    ft_sum[c.j] += c.tangential;
  }
  for (std::size_t i = 0; i < n; ++i) f.disks[i].torque = ft_sum[i] != 0 ? -p.radius[i] * ft_sum[i] : 0.0;  // as ForceRow::torque
  return f;
}

std::optional<DumpFormat> parse_dump_format(std::string_view name) {
  if (name == "json") return DumpFormat::json;
  if (name == "lammps") return DumpFormat::lammps;
  if (name == "vtu") return DumpFormat::vtu;
  return std::nullopt;
}

std::string format_number(double v) {
  if (std::isnan(v)) return "nan";
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  char buf[32];
  const auto r = std::to_chars(buf, buf + sizeof buf, v);
  return std::string(buf, r.ptr);
}

}  // namespace dilatancy
