// The dump writers (dump.hpp) on a known small frame, the frame captured from a state, the JSON
// round trip (engine_json's dump_json and frame_from_json), stable identities under the
// spatial sort, and a trajectory's observer: its frames at every K steps and a run unchanged.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <sstream>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "dilatancy/dump.hpp"
#include "dilatancy/engine.hpp"
#include "dilatancy/neighbor_list.hpp"
#include "engine_json.hpp"
#include "scenes.hpp"

namespace dilatancy {
namespace {

// Two bulk disks touching each other and the walls' one disk each: every column distinct.
Frame known_frame() {
  Frame f;
  f.step = 1200;
  f.time = 60.5;
  f.lx = 4;
  f.ly = 3;
  f.walls = true;
  f.wall_diameter = 1;
  f.y_bottom = -1.5;
  f.y_top = 1.5;
  f.disks = {
      {3, DiskKind::bulk, 0.25, -0.5, 0.125, -0.0625, 0.5, 1, 1e-3, -2e-3, 3e-4},
      {1, DiskKind::bulk, 3.75, 0.25, -1e-17, 2, -0.25, 0.7, -1e-3, 2e-3, -3e-4},
      {4, DiskKind::bottom_wall, 0.5, -1.5, 0.01, 0, 0, 1, 0, 0.5, 0},
      {5, DiskKind::top_wall, 0.5, 1.5, -0.01, 0, 0, 1, 0, -0.5, 0},
  };
  f.contacts = {{0, 1, 0.0123, -0.004, true}, {0, 2, 0.1, 1.0 / 3.0, false}};
  return f;
}

std::vector<std::string> lines(const std::string& text) {
  std::vector<std::string> out;
  std::istringstream in(text);
  for (std::string l; std::getline(in, l);) out.push_back(l);
  return out;
}

std::size_t occurrences(const std::string& text, const std::string& what) {
  std::size_t n = 0;
  for (auto at = text.find(what); at != std::string::npos; at = text.find(what, at + what.size())) ++n;
  return n;
}

TEST(Dump, NumbersAreShortestExact) {
  EXPECT_EQ(format_number(0.1), "0.1");
  EXPECT_EQ(format_number(1.0 / 3.0), "0.3333333333333333");
  EXPECT_EQ(format_number(-1e-17), "-1e-17");
  EXPECT_EQ(format_number(8), "8");
  EXPECT_EQ(format_number(std::numeric_limits<double>::quiet_NaN()), "nan");
  for (double v : {std::numbers::pi, 5.378807188787502, 1e-300, -2.2250738585072014e-308, 123456789.125})
    EXPECT_EQ(std::stod(format_number(v)), v) << format_number(v);
}

TEST(Dump, ParsesFormats) {
  EXPECT_EQ(parse_dump_format("json"), DumpFormat::json);
  EXPECT_EQ(parse_dump_format("lammps"), DumpFormat::lammps);
  EXPECT_EQ(parse_dump_format("vtu"), DumpFormat::vtu);
  EXPECT_FALSE(parse_dump_format("LAMMPS"));
  EXPECT_FALSE(parse_dump_format(""));
  EXPECT_FALSE(parse_dump_format("xyz"));
}

TEST(Dump, LammpsAtomsOfAKnownFrame) {
  std::string text;
  append_lammps_atoms(text, known_frame());
  const std::vector<std::string> expected = {
      "ITEM: UNITS",
      "lj",
      "ITEM: TIME",
      "60.5",
      "ITEM: TIMESTEP",
      "1200",
      "ITEM: NUMBER OF ATOMS",
      "4",
      "ITEM: BOX BOUNDS pp ff pp",
      "0 4",
      "-2 2",  // the rows' outer edges: y_bottom − d_w/2, y_top + d_w/2
      "-0.5 0.5",
      "ITEM: ATOMS id type x y vx vy radius omegaz fx fy tqz",
      "3 1 0.25 -0.5 0.125 -0.0625 0.5 0.5 0.001 -0.002 3e-04",  // the shortest form
      "1 1 3.75 0.25 -1e-17 2 0.35 -0.25 -0.001 0.002 -3e-04",
      "4 2 0.5 -1.5 0.01 0 0.5 0 0 0.5 0",
      "5 3 0.5 1.5 -0.01 0 0.5 0 0 -0.5 0",
  };
  EXPECT_EQ(lines(text), expected);
  // A trajectory: frames one after the other in one file.
  append_lammps_atoms(text, known_frame());
  EXPECT_EQ(occurrences(text, "ITEM: TIMESTEP\n"), 2u);
  EXPECT_EQ(lines(text).size(), 2 * expected.size());
}

TEST(Dump, LammpsLocalOfAKnownFrame) {
  std::string text;
  append_lammps_local(text, known_frame());
  const std::vector<std::string> expected = {
      "ITEM: UNITS",
      "lj",
      "ITEM: TIME",
      "60.5",
      "ITEM: TIMESTEP",
      "1200",
      "ITEM: NUMBER OF ENTRIES",
      "2",
      "ITEM: BOX BOUNDS pp ff pp",
      "0 4",
      "-2 2",
      "-0.5 0.5",
      "ITEM: ENTRIES index id1 id2 fn ft sliding",
      "1 3 1 0.0123 -0.004 1",  // atom ids, not indices
      "2 3 4 0.1 0.3333333333333333 0",
  };
  EXPECT_EQ(lines(text), expected);
}

TEST(Dump, LammpsBoxWithoutWallsIsPeriodicInY) {
  Frame f = known_frame();
  f.walls = false;
  f.periodic_y = true;
  f.disks.resize(2);
  f.contacts.resize(1);
  std::string text;
  append_lammps_atoms(text, f);
  const auto l = lines(text);
  EXPECT_EQ(l[8], "ITEM: BOX BOUNDS pp pp pp");
  EXPECT_EQ(l[10], "0 3");
}

TEST(Dump, VtuDisksOfAKnownFrame) {
  const std::string v = vtu_disks(known_frame());
  EXPECT_EQ(v.rfind("<?xml version=\"1.0\"?>\n<VTKFile type=\"UnstructuredGrid\"", 0), 0u);
  EXPECT_NE(v.find("<Piece NumberOfPoints=\"4\" NumberOfCells=\"4\">"), std::string::npos);
  for (const char* a : {"Name=\"id\"", "Name=\"kind\"", "Name=\"velocity\" NumberOfComponents=\"3\"",
                        "Name=\"omega\"", "Name=\"diameter\"", "Name=\"force\" NumberOfComponents=\"3\"",
                        "Name=\"torque\"", "Name=\"Points\" NumberOfComponents=\"3\"", "Name=\"TimeValue\"",
                        "Name=\"connectivity\"", "Name=\"offsets\"", "Name=\"types\""})
    EXPECT_EQ(occurrences(v, a), 1u) << a;
  EXPECT_NE(v.find(">60.5</DataArray>"), std::string::npos);  // TimeValue
  EXPECT_NE(v.find("          0.25 -0.5 0\n          3.75 0.25 0\n"), std::string::npos);  // points
  EXPECT_NE(v.find("          -1e-17 2 0\n"), std::string::npos);  // the second disk's velocity
  EXPECT_NE(v.find("          1\n          1\n          1\n          1\n"), std::string::npos);  // VTK_VERTEX
  EXPECT_NE(v.find("          3\n          1\n          4\n          5\n"), std::string::npos);  // ids
  EXPECT_NE(v.find("          1\n          1\n          2\n          3\n"), std::string::npos);  // kinds
  const std::string tail = "  </UnstructuredGrid>\n</VTKFile>\n";
  EXPECT_EQ(v.substr(v.size() - tail.size()), tail);
}

TEST(Dump, VtuContactsOfAKnownFrame) {
  Frame f = known_frame();
  const std::string v = vtu_contacts(f);
  EXPECT_NE(v.find("<Piece NumberOfPoints=\"4\" NumberOfCells=\"2\">"), std::string::npos);
  for (const char* a : {"Name=\"id1\"", "Name=\"id2\"", "Name=\"normal\"", "Name=\"tangential\"", "Name=\"sliding\""})
    EXPECT_EQ(occurrences(v, a), 1u) << a;
  // Disk 1 sits across the seam from disk 0 (x 3.75 against 0.25): its end is its image at −0.25.
  EXPECT_NE(v.find("          0.25 -0.5 0\n          -0.25 0.25 0\n          0.25 -0.5 0\n          0.5 -1.5 0\n"),
            std::string::npos);
  EXPECT_NE(v.find("          0 1\n          2 3\n"), std::string::npos);  // connectivity, two a line
  EXPECT_NE(v.find("          2\n          4\n"), std::string::npos);      // offsets
  EXPECT_NE(v.find("          3\n          3\n"), std::string::npos);      // VTK_LINE
}

TEST(Dump, PvdAndContactPaths) {
  const std::string p = pvd_collection({{0, "t_0.vtu", "t_0.contacts.vtu"}, {2.5, "a&b.vtu", "a&b.contacts.vtu"}});
  EXPECT_NE(p.find("<VTKFile type=\"Collection\""), std::string::npos);
  EXPECT_NE(p.find("<DataSet timestep=\"0\" group=\"\" part=\"0\" file=\"t_0.vtu\"/>"), std::string::npos);
  EXPECT_NE(p.find("<DataSet timestep=\"2.5\" group=\"\" part=\"1\" file=\"a&amp;b.contacts.vtu\"/>"), std::string::npos);
  EXPECT_EQ(occurrences(p, "<DataSet "), 4u);
  EXPECT_EQ(vtu_contacts_path("out/final.vtu"), "out/final.contacts.vtu");
  EXPECT_EQ(vtu_contacts_path("final"), "final.contacts.vtu");
}

// A frame from a running scene: the disks' forces are their contacts' forces summed.
TEST(Dump, CaptureSumsContactForces) {
  SceneSetup st = prepare_scene(testing::periodic_packing(64, 0.84, 1e-3, 0.5, 7));
  StepSums sums;
  advance(st.state, st.effects, st.settings, 4000, sums);  // shed the placement overlaps
  testing::step_once(st);
  const Frame f = capture_frame(st.state, st.effects, st.settings);
  ASSERT_EQ(f.disks.size(), 64u);
  ASSERT_GT(f.contacts.size(), 32u);
  EXPECT_TRUE(f.periodic_y);
  EXPECT_FALSE(f.walls);
  std::vector<double> fx(64, 0), fy(64, 0), ft(64, 0);
  bool sliding = false, sticking = false;
  for (const FrameContact& c : f.contacts) {
    const FrameDisk &a = f.disks[c.i], &b = f.disks[c.j];
    double dx = a.x - b.x, dy = a.y - b.y;
    dx -= f.lx * std::nearbyint(dx / f.lx);
    dy -= f.ly * std::nearbyint(dy / f.ly);
    const double r = std::hypot(dx, dy);
    EXPECT_LE(r, (a.diameter + b.diameter) / 2 + 1e-12);
    const double nx = dx / r, ny = dy / r;
    fx[c.i] += c.normal * nx - c.tangential * ny;
    fy[c.i] += c.normal * ny + c.tangential * nx;
    fx[c.j] -= c.normal * nx - c.tangential * ny;
    fy[c.j] -= c.normal * ny + c.tangential * nx;
    ft[c.i] += c.tangential;
    ft[c.j] += c.tangential;
    (c.sliding ? sliding : sticking) = true;
  }
  EXPECT_TRUE(sticking);
  double sum_x = 0, sum_y = 0;
  for (std::size_t i = 0; i < 64; ++i) {
    const FrameDisk& d = f.disks[i];
    EXPECT_EQ(d.id, i + 1);  // an explicit scene is never renumbered
    EXPECT_EQ(d.kind, DiskKind::bulk);
    EXPECT_GE(d.x, 0);
    EXPECT_LT(d.x, f.lx);
    EXPECT_GE(d.y, 0);
    EXPECT_LT(d.y, f.ly);
    EXPECT_NEAR(d.fx, fx[i], 1e-15);
    EXPECT_NEAR(d.fy, fy[i], 1e-15);
    EXPECT_NEAR(d.torque, -d.diameter / 2 * ft[i], 1e-15);
    EXPECT_EQ(d.vx, st.state.particles.ux[i]);
    EXPECT_EQ(d.omega, st.state.particles.spin[i]);
    sum_x += d.fx;
    sum_y += d.fy;
  }
  EXPECT_NEAR(sum_x, 0, 1e-14);  // action and reaction
  EXPECT_NEAR(sum_y, 0, 1e-14);
  (void)sliding;
}

// Every number survives dump_json and frame_from_json bit for bit.
TEST(Dump, JsonRoundTripIsExact) {
  const ProtocolResult r = run_protocol(testing::one_fast_cycle(40, 0.5, 0.05));
  const Frame f = capture_frame(r.final_state, r.shear_effects, r.final_settings);
  ASSERT_EQ(f.count(DiskKind::bulk), 40u);
  ASSERT_EQ(f.count(DiskKind::bottom_wall), static_cast<std::size_t>(r.wall_disks));
  ASSERT_EQ(f.count(DiskKind::top_wall), static_cast<std::size_t>(r.wall_disks));
  const nlohmann::json j = json::dump_json(f);
  const Frame g = json::frame_from_json(nlohmann::json::parse(j.dump()));
  EXPECT_EQ(g.step, f.step);
  EXPECT_EQ(g.time, f.time);
  EXPECT_EQ(g.lx, f.lx);
  EXPECT_EQ(g.ly, f.ly);
  EXPECT_EQ(g.walls, f.walls);
  EXPECT_EQ(g.wall_diameter, f.wall_diameter);
  EXPECT_EQ(g.y_bottom, f.y_bottom);
  EXPECT_EQ(g.y_top, f.y_top);
  ASSERT_EQ(g.disks.size(), f.disks.size());
  for (std::size_t i = 0; i < f.disks.size(); ++i) {
    const FrameDisk &a = f.disks[i], &b = g.disks[i];
    EXPECT_EQ(a.id, b.id);
    EXPECT_EQ(a.kind, b.kind);
    for (auto field : {&FrameDisk::x, &FrameDisk::y, &FrameDisk::vx, &FrameDisk::vy, &FrameDisk::omega,
                       &FrameDisk::diameter, &FrameDisk::fx, &FrameDisk::fy, &FrameDisk::torque})
      EXPECT_EQ(a.*field, b.*field) << "disk " << i;
  }
  ASSERT_EQ(g.contacts.size(), f.contacts.size());
  for (std::size_t k = 0; k < f.contacts.size(); ++k) {
    EXPECT_EQ(g.contacts[k].i, f.contacts[k].i);
    EXPECT_EQ(g.contacts[k].j, f.contacts[k].j);
    EXPECT_EQ(g.contacts[k].normal, f.contacts[k].normal);
    EXPECT_EQ(g.contacts[k].tangential, f.contacts[k].tangential);
    EXPECT_EQ(g.contacts[k].sliding, f.contacts[k].sliding);
  }
  // The writers then give the same text from either.
  std::string a, b;
  append_lammps_atoms(a, f);
  append_lammps_atoms(b, g);
  EXPECT_EQ(a, b);
  EXPECT_EQ(vtu_contacts(f), vtu_contacts(g));
  // The picture's keys are as before (web/js/snapshot.js reads them).
  EXPECT_EQ(j["particles"]["x"].size(), 40u);
  EXPECT_EQ(j["particles"]["diameter"].size(), 40u);
  EXPECT_EQ(j["walls"]["bottom"]["x"].size(), static_cast<std::size_t>(r.wall_disks));
  EXPECT_TRUE(j["contacts"][0].contains("wall"));
}

TEST(Dump, FrameFromJsonNamesWhatIsMissingOrUnknown) {
  const ProtocolResult r = run_protocol(testing::one_fast_cycle(40, 0.5, 0.05));
  nlohmann::json j = json::dump_json(r.final_state, r.shear_effects, r.final_settings);
  auto refused = [](const nlohmann::json& bad) -> std::string {
    try {
      json::frame_from_json(bad);
    } catch (const InvalidParameter& e) {
      return e.field();
    }
    return "(accepted)";
  };
  nlohmann::json old = j;  // a snapshot stored before velocities were kept
  old["particles"].erase("vx");
  EXPECT_EQ(refused(old), "particles.vx");
  nlohmann::json shortened = j;
  shortened["walls"]["top"]["fy"].erase(0);
  EXPECT_EQ(refused(shortened), "walls.top.fy");
  nlohmann::json far = j;
  far["contacts"][0]["j"] = 100000;
  EXPECT_EQ(refused(far), "contacts[0].j");
  EXPECT_EQ(refused(nlohmann::json::array()), "snapshot");
  // The one strict reader: a key dump_json does not write is refused, naming it.
  nlohmann::json typo = j;
  typo["walls"]["bottom"]["omgea"] = typo["walls"]["bottom"]["omega"];
  EXPECT_EQ(refused(typo), "walls.bottom.omgea");
  nlohmann::json extra = j;
  extra["contacts"][0]["force"] = 1.0;
  EXPECT_EQ(refused(extra), "contacts[0].force");
  nlohmann::json nulls = j;  // non-finite numbers are written as null and read back as NaN
  nulls["particles"]["fx"][0] = nullptr;
  EXPECT_TRUE(std::isnan(json::frame_from_json(nulls).disks[0].fx));
}

// The spatial sort renumbers rows; each disk's tag goes with it, so ids name disks.
TEST(Dump, TagsFollowTheSpatialSort) {
  State s = make_protocol_state(testing::one_fast_cycle(200, 0.5, 0.05));
  const std::vector<double> radius = s.particles.radius, inv_mass = s.particles.inv_mass;
  s.pairs.sort_spatially = true;
  build_pairs(s);
  std::vector<bool> seen(s.n_total(), false);
  bool moved = false;
  for (std::size_t i = 0; i < s.n_total(); ++i) {
    const std::uint32_t t = s.particles.tag[i];
    ASSERT_LT(t, s.n_total());
    EXPECT_FALSE(seen[t]);
    seen[t] = true;
    EXPECT_EQ(s.particles.radius[i], radius[t]);
    EXPECT_EQ(s.particles.inv_mass[i], inv_mass[t]);
    if (i >= s.n_bulk) {
      EXPECT_EQ(t, i);  // wall disks stay last, in order
    }
    moved = moved || t != i;
  }
  EXPECT_TRUE(moved);
}

struct Recorder final : StepObserver {
  std::vector<long long> steps;
  std::vector<Frame> frames;
  void on_step(const State& s, const EffectSet& e, const StepSettings& settings) override {
    steps.push_back(s.step);
    frames.push_back(capture_frame(s, e, settings));
  }
};

// A trajectory: frames at every K steps from step 0, and the run itself unchanged bit for bit.
TEST(Dump, ObserverSeesEveryKStepsAndChangesNothing) {
  Scene sc = testing::periodic_packing(64, 0.7, 1e-3, 0.5, 3);  // placement overlaps within the bound
  sc.steps = 1000;
  sc.sample_every = 300;  // chunks of 300, 300, 300, 100: frames fall inside and between chunks
  const SceneResult plain = run_scene(sc);
  Recorder rec;
  rec.every = 70;
  const SceneResult watched = run_scene(sc, &rec);
  std::vector<long long> expected;
  for (long long k = 0; k <= 1000; k += 70) expected.push_back(k);
  EXPECT_EQ(rec.steps, expected);
  EXPECT_EQ(watched.final.settings.observer, nullptr);
  ASSERT_EQ(plain.samples.size(), watched.samples.size());
  for (std::size_t k = 0; k < plain.samples.size(); ++k) {
    EXPECT_EQ(plain.samples[k].kinetic_energy, watched.samples[k].kinetic_energy);
    EXPECT_EQ(plain.samples[k].elastic_energy, watched.samples[k].elastic_energy);
    EXPECT_EQ(plain.samples[k].contacts, watched.samples[k].contacts);
  }
  const auto& a = plain.final.state.particles;
  const auto& b = watched.final.state.particles;
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.vx, b.vx);
  EXPECT_EQ(a.spin, b.spin);
  EXPECT_EQ(plain.final.state.pairs.history, watched.final.state.pairs.history);

  // The protocol through RunControl::observer: the same result with and without frames, and
  // frames from every phase with the disks' identities kept.
  const ProtocolParams prm = testing::one_fast_cycle(40, 0.5, 0.05);
  const ProtocolResult p0 = run_protocol(prm);
  Recorder prec;
  prec.every = 500;
  RunControl control;
  control.observer = &prec;
  const ProtocolResult p1 = run_protocol(prm, control);
  EXPECT_EQ(p0.delta_phi, p1.delta_phi);
  EXPECT_EQ(p0.series.shear_stress, p1.series.shear_stress);
  EXPECT_EQ(p0.final_state.particles.x, p1.final_state.particles.x);
  EXPECT_EQ(p1.final_settings.observer, nullptr);
  ASSERT_GT(prec.frames.size(), 3u);
  EXPECT_EQ(prec.steps.front(), 0);
  for (const Frame& f : prec.frames) {
    std::vector<bool> seen(f.disks.size() + 1, false);
    for (const FrameDisk& d : f.disks) {
      ASSERT_GE(d.id, 1u);
      ASSERT_LE(d.id, f.disks.size());
      EXPECT_FALSE(seen[d.id]);
      seen[d.id] = true;
    }
  }
  // Disk 1 (a d = 1 disk at the start) is a d = 1 disk in the last frame too, wherever its row.
  const Frame& last = prec.frames.back();
  for (const FrameDisk& d : last.disks)
    if (d.id <= 10) {
      EXPECT_EQ(d.diameter, 1.0) << "id " << d.id;
    }
}

}  // namespace
}  // namespace dilatancy
