// dilatancy-bench: how fast the engine steps a dense sheared packing.
//
// For each case (μ), it prepares N disks of the four sizes under P̂ = 2e-3 between the walls
// by the paper's protocol (shortened: fast growth, one fast shear cycle at γ0,eff = 0.1), then
// switches the drive to the paper's Ω/2π = 1e-4 at the same γ0,eff, warms up and times a fixed
// number of steps on one core, `repeats` times. It prints JSON; times are medians.
#include <sys/resource.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <ctime>
#include <cstdio>
#include <cstdlib>
#include <numbers>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "command_line.hpp"
#include "dilatancy/checkpoint.hpp"
#include "dilatancy/engine.hpp"
#include "engine_json.hpp"
#include "flag_values.hpp"

namespace {

struct Options {
  int n = 4000;
  long long steps = 20000;
  long long warmup = 2000;
  int repeats = 3;
  double skin = 0.15;
  std::vector<double> mus{1.0, 0.0};
  dilatancy::PairLoop pair_loop = dilatancy::PairLoop::fastest;
  int threads = 1;  // one run's steps on a team (StepSettings::threads)
  std::string lammps_data;  // where to write the first case's prepared packing, if given
  long long relax_max_steps = 100000;  // the preparation's relaxation cap
  double prep_gamma = 0.1;             // the preparation's (and the timed steps') strain amplitude
  std::vector<int> also_threads;       // the same prepared packing timed again on these
  std::string packing;                 // the prepared packing's checkpoint: read, else written
  int normal_law = 0;                  // the contact law (ProtocolParams::normal_law)
  double dt = 0.05;                    // the time step (Hertz's limit at P = 2e-3 is 0.043)
};

namespace cl = dilatancy::command_line;

// The range of a ParamSpec key, for the flags that set one (--n, --skin, --mu).
cl::NumberRange range_of(const char* key, double min = -1) {
  const dilatancy::ParamSpec& spec = *dilatancy::find_param(key);
  return {.min = min >= 0 ? min : spec.min, .max = spec.max, .min_exclusive = spec.min_exclusive, .integer = spec.integer};
}

// Reads the line; nothing (after printing the help) when --help was asked. Throws UsageError.
std::optional<Options> parse(int argc, char** argv) {
  Options o;
  CLI::App app(
      "Times the engine stepping a dense sheared packing on one core (or --threads), and prints JSON (medians of "
      "--repeats).",
      "dilatancy-bench");
  cl::configure(app,
                "dilatancy-bench [--quick] [--n N] [--steps S] [--warmup W] [--repeats R] [--skin S] [--mu M]...\n"
                "                       [--pair-loop fastest|avx2|portable] [--threads T] [--lammps-data FILE]");
  const CLI::Option* quick =
      app.add_flag("--quick")->description("N = 1000, 2000 steps, 1 repeat: seconds, for a smoke test; the flags "
                                           "below override it, wherever they stand");
  Options given;  // the flags' values, kept apart until --quick is known
  const CLI::Option* n = cl::add_number(app, "--n", given.n, range_of("n", 40), "bulk disks, a multiple of 4");
  const CLI::Option* steps =
      cl::add_number(app, "--steps", given.steps, {.min = 1, .max = 1e12, .integer = true}, "timed steps per repeat");
  const CLI::Option* warmup =
      cl::add_number(app, "--warmup", given.warmup, {.min = 0, .max = 1e12, .integer = true},
                     "steps before the timed ones, once (on --threads) before all thread counts");
  const CLI::Option* repeats =
      cl::add_number(app, "--repeats", given.repeats, {.min = 1, .max = 1000, .integer = true},
                     "timed runs of --steps; the figures are their medians");
  cl::add_number(app, "--skin", o.skin, range_of("skin"), "Verlet-list skin in units of d0");
  std::vector<std::string> mus;
  app.add_option("--mu", mus, "a case's friction coefficient; repeat the flag for more cases (default: 1 and 0)")
      ->check(cl::number_in(range_of("mu")))
      ->expected(1)
      ->allow_extra_args(false)  // one value a flag: `--mu 1 2` leaves 2 stray
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)  // a list: each --mu adds a case
      ->type_name("M");
  std::string law = "linear_dashpot";
  app.add_option("--normal-law", law,
                 "the contact law, as dilatancy-run's --normal_law: linear_dashpot or hertz_material")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            const dilatancy::ParamSpec& spec = *dilatancy::find_param("normal_law");
            for (const char* c : spec.choices)
              if (text == c) return "";
            return "must be linear_dashpot or hertz_material, got '" + text + "'";
          },
          ""))
      ->type_name("NAME")
      ->capture_default_str();
  cl::add_number(app, "--dt", o.dt, range_of("dt"), "time step (below the law's stability limit at P = 2e-3)");
  std::string pair_loop = "fastest";
  app.add_option("--pair-loop", pair_loop,
                 "avx2: time the AVX2 pair loop even where the AVX-512 one would run; portable: the "
                 "portable loop even where a hand-vectorised one would")
      ->check(CLI::Validator(
          [](std::string& text) -> std::string {
            return text == "fastest" || text == "avx2" || text == "portable"
                       ? ""
                       : "must be fastest, avx2 or portable, got '" + text + "'";
          },
          ""))
      ->type_name("fastest|avx2|portable")
      ->capture_default_str();
  cl::add_number(app, "--threads", o.threads, {.min = 1, .max = dilatancy::kMaxThreads, .integer = true},
                 "threads for one run's steps, the preparation's too (fewer for a small N: "
                 "\"threads_used\" says)");
  cl::add_number(app, "--relax-max-steps", o.relax_max_steps, range_of("relax_max_steps"),
                 "the preparation's relaxation cap: a shorter one times a packing that is dense but not "
                 "quite at rest, for large N (the relaxation of N = 10^6 is most of its preparation)");
  cl::add_number(app, "--gamma", o.prep_gamma, range_of("gamma"),
                 "the strain amplitude of the preparation's fast cycle and of the timed steps (a large N "
                 "with a short relaxation may need a gentler one)");
  app.add_option("--also-threads", o.also_threads,
                 "time the same prepared packing again on this many threads (repeat the flag for more): "
                 "one preparation for several thread counts, timed in turn repeat by repeat "
                 "(ratio_to_first: each repeat against the --threads one of its round)")
      ->check(CLI::Range(1, dilatancy::kMaxThreads))
      ->expected(1)
      ->allow_extra_args(false)
      ->multi_option_policy(CLI::MultiOptionPolicy::TakeAll)
      ->type_name("T");
  app.add_option("--packing", o.packing,
                 "keep the preparation: resume from this checkpoint where it exists (made with the same "
                 "--n, --mu, --gamma, --relax-max-steps and --skin, else refused), else prepare and write it "
                 "there at the start of the fast cycle; one --mu only. For repeated timings at large N")
      ->check(cl::file_name())
      ->type_name("FILE");
  app.add_option("--lammps-data", o.lammps_data,
                 "the first case's prepared bulk disks as a LAMMPS data file (atom_style sphere, 2D, y "
                 "periodic), for scripts/lammps-compare.sh")
      ->check(cl::file_name())
      ->type_name("FILE");

  const cl::Parsed parsed = cl::parse(app, argc, argv);
  if (parsed.help) {
    std::fputs(parsed.help_text.c_str(), stdout);
    return std::nullopt;
  }
  if (quick->count() > 0) {
    o.n = 1000;
    o.steps = 2000;
    o.warmup = 200;
    o.repeats = 1;
  }
  if (n->count() > 0) o.n = given.n;
  if (steps->count() > 0) o.steps = given.steps;
  if (warmup->count() > 0) o.warmup = given.warmup;
  if (repeats->count() > 0) o.repeats = given.repeats;
  if (o.n % 4 != 0) throw cl::UsageError("--n: must be a multiple of 4, got " + std::to_string(o.n));
  if (!mus.empty()) {
    o.mus.clear();
    for (const std::string& mu : mus) o.mus.push_back(*cl::parse_finite_number(mu));
  }
  if (!o.packing.empty() && o.mus.size() != 1)
    throw cl::UsageError("--packing: needs exactly one --mu (a packing is prepared for one friction), got " +
                         std::to_string(o.mus.size()));
  o.normal_law = static_cast<int>(dilatancy::choice_value(*dilatancy::find_param("normal_law"), law));
  o.pair_loop = pair_loop == "portable" ? dilatancy::PairLoop::portable
                : pair_loop == "avx2"   ? dilatancy::PairLoop::avx2
                                        : dilatancy::PairLoop::fastest;
  return o;
}

// Which clone of the hot loops the loader picked (stepper.hpp), or "native" for a build tuned
// with -march=native, which has no clones.
std::string kernel_isa() {
#if defined(__AVX2__)
  return "native (-march of the build machine)";
#elif defined(__x86_64__) && defined(__GNUC__) && !defined(__clang__)
  if (__builtin_cpu_supports("x86-64-v4")) return "x86-64-v4 (AVX-512) clone";
  if (__builtin_cpu_supports("x86-64-v3")) return "x86-64-v3 (AVX2) clone";
  return "x86-64 baseline";
#else
  return "portable";
#endif
}

double thread_cpu_s() {
  timespec t{};
  clock_gettime(CLOCK_THREAD_CPUTIME_ID, &t);
  return static_cast<double>(t.tv_sec) + 1e-9 * static_cast<double>(t.tv_nsec);
}

double median(std::vector<double> v) {
  std::sort(v.begin(), v.end());
  const std::size_t m = v.size() / 2;
  return v.size() % 2 ? v[m] : 0.5 * (v[m - 1] + v[m]);
}

// The bulk disks of a prepared packing as a LAMMPS data file (atom_style sphere: id type
// diameter density x y z), with their velocities: the same disks, density and velocities for
// LAMMPS to time. The walls are left out and y made periodic, the box one wall row shorter than
// the rows' distance so the packing closes on itself at about its density. Density 4/π: LAMMPS
// takes a 2D disk's mass as π r² ρ, so m = d² as here.
void write_lammps_data(const dilatancy::State& s, const std::string& path) {
  const auto& p = s.particles;
  const double y0 = s.walls.y_bottom + 0.5 * s.walls.diameter;
  const double ly = s.walls.y_top - s.walls.y_bottom - s.walls.diameter;
  std::FILE* f = std::fopen(path.c_str(), "w");
  if (!f) throw std::runtime_error("cannot write " + path);
  std::fprintf(f, "dilatancy-bench: %zu disks of a sheared packing (d0 = m0 = kn = 1)\n\n", s.n_bulk);
  std::fprintf(f, "%zu atoms\n1 atom types\n\n", s.n_bulk);
  std::fprintf(f, "0 %.17g xlo xhi\n%.17g %.17g ylo yhi\n-0.5 0.5 zlo zhi\n\nAtoms # sphere\n\n",
               s.box.lx, y0, y0 + ly);
  auto wrap = [](double v, double lo, double len) { return v - len * std::floor((v - lo) / len); };
  for (std::size_t i = 0; i < s.n_bulk; ++i)
    std::fprintf(f, "%zu 1 %.17g %.17g %.17g %.17g 0\n", i + 1, 2 * p.radius[i], 4 / std::numbers::pi,
                 wrap(p.x[i], 0, s.box.lx), wrap(p.y[i], y0, ly));
  std::fprintf(f, "\nVelocities\n\n");
  for (std::size_t i = 0; i < s.n_bulk; ++i)
    std::fprintf(f, "%zu %.17g %.17g 0 0 0 %.17g\n", i + 1, p.vx[i], p.vy[i], p.spin[i]);
  if (std::fclose(f) != 0) throw std::runtime_error("cannot write " + path);
}

nlohmann::json run_case(const Options& o, double mu) {
  nlohmann::json cases = nlohmann::json::array();
  using namespace dilatancy;
  ProtocolParams p;
  p.n = o.n;
  p.mu = mu;
  p.pressure = 2e-3;
  p.gamma = o.prep_gamma;
  p.frequency = 1e-2;  // preparation only: one fast cycle
  p.transient_cycles = 0;
  p.measured_cycles = 1;
  p.growth_steps = 4000;
  p.samples_per_cycle = 4;
  p.relax_max_steps = o.relax_max_steps;
  p.skin = o.skin;
  p.normal_law = o.normal_law;
  p.dt = o.dt;
  RunControl control;
  control.threads = o.threads;
  // --packing: the preparation up to the fast cycle is read back, or written at its start.
  std::optional<ProtocolCheckpoint> kept;
  if (!o.packing.empty()) {
    if (std::FILE* f = std::fopen(o.packing.c_str(), "rb")) {
      std::fclose(f);
      try {
        kept = read_checkpoint_file(o.packing);
        check_resumable(*kept, p);
      } catch (const CheckpointError& e) {
        throw std::runtime_error("--packing " + o.packing + ": " + e.what());
      }
      control.resume = &*kept;
    } else {
      control.checkpoint_due = [] { return true; };
      control.checkpoint = [&o](const ProtocolCheckpoint& ck) {
        if (ck.cursor.phase == ProtocolCursor::Phase::shear && ck.cursor.shear.steps_done == 0)
          write_file_atomically(o.packing, encode_checkpoint(ck));
        return true;
      };
    }
  }
  const auto prep_t0 = std::chrono::steady_clock::now();
  ProtocolResult prep = run_protocol(p, control);
  const double prep_s = std::chrono::duration<double>(std::chrono::steady_clock::now() - prep_t0).count();
  State s = std::move(prep.final_state);
  StepSettings set = prep.final_settings;
  set.drive.omega = 2 * std::numbers::pi * 1e-4;  // the paper's frequency for the timed steps
  const EffectSet e = prep.shear_effects;
  if (!o.lammps_data.empty() && mu == o.mus.front()) write_lammps_data(s, o.lammps_data);

  std::vector<int> thread_counts{o.threads};
  thread_counts.insert(thread_counts.end(), o.also_threads.begin(), o.also_threads.end());
  // The warm-up once, on --threads: the drive's switch to the slow frequency leaves the
  // packing ringing for a while (rebuilds come often), longer the larger the box.
  StepSums sums;
  set.threads = o.threads;
  advance(s, e, set, o.warmup, sums);
  // The thread counts timed in turn, repeat by repeat, each on its own copy of the packing
  // (its own path from the same start): a slow spell of a shared machine then falls on
  // neighbouring repeats of every count, and each repeat's ratio to the first count's compares
  // runs a few seconds apart.
  const std::size_t counts = thread_counts.size();
  std::vector<State> states(counts);
  for (std::size_t k = 1; k < counts; ++k) states[k] = s;
  states[0] = std::move(s);
  std::vector<std::vector<double>> ns(counts), cpu_ns(counts), sps(counts);
  std::vector<long long> rebuilds(counts, 0);
  for (int r = 0; r < o.repeats; ++r)
    for (std::size_t k = 0; k < counts; ++k) {
      State& run = states[k];
      set.threads = thread_counts[k];
      const long long builds0 = run.pairs.builds;
      const auto t0 = std::chrono::steady_clock::now();
      const double cpu0 = thread_cpu_s();
      advance(run, e, set, o.steps, sums);
      const double sec = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
      const double cpu = thread_cpu_s() - cpu0;
      ns[k].push_back(sec * 1e9 / (static_cast<double>(o.steps) * run.n_bulk));
      cpu_ns[k].push_back(cpu * 1e9 / (static_cast<double>(o.steps) * run.n_bulk));
      sps[k].push_back(o.steps / sec);
      rebuilds[k] = run.pairs.builds - builds0;
    }
  for (std::size_t k = 0; k < counts; ++k) {
    State& timed = states[k];
    set.threads = thread_counts[k];
    std::vector<double> ratio;
    for (int r = 0; r < o.repeats; ++r) ratio.push_back(ns[k][r] / ns[0][r]);
    ContactObservation obs;
    advance(timed, e, set, 1, sums, &obs);
    nlohmann::json c;
    c["mu"] = mu;
    c["n"] = o.n;
    c["wall_disks_per_row"] = timed.walls.disks_per_wall;
    c["steps"] = o.steps;
    c["skin"] = o.skin;
    c["repeats"] = o.repeats;
    c["threads"] = thread_counts[k];
    c["threads_used"] = step_threads(timed, set);
    c["ns_per_particle_step"] = median(ns[k]);
    c["ns_per_particle_step_all"] = ns[k];
    // Each repeat's time over the first thread count's in the same round (timed in turn): for
    // --threads 2 --also-threads 1, the one-thread case's is the speed-up of two threads.
    c["ratio_to_first_all"] = ratio;
    c["ratio_to_first"] = median(ratio);
    // The same on the calling thread's CPU clock: on a shared machine wall time also counts the
    // time the thread waited for a core; the two agree on a quiet one. With threads, only the
    // caller's share.
    c["cpu_ns_per_particle_step"] = median(cpu_ns[k]);
    c["steps_per_s"] = median(sps[k]);
    c["contacts_per_particle"] = static_cast<double>(obs.contacts) / timed.n_bulk;
    c["pairs_per_particle"] = static_cast<double>(timed.pairs.size()) / timed.n_bulk;
    c["neighbor_rebuilds"] = rebuilds[k];
    c["phi"] = area_fraction(timed);
    c["preparation_s"] = prep_s;  // with --packing read back: the fast cycle only
    c["packing_read"] = kept.has_value();
    c["relaxation_steps"] = prep.relaxation.steps;
    // The process's peak resident memory so far (getrusage, kB on Linux), over the disks.
    rusage usage{};
    getrusage(RUSAGE_SELF, &usage);
    c["peak_rss_mb"] = static_cast<double>(usage.ru_maxrss) / 1024.0;
    c["peak_rss_bytes_per_disk"] = static_cast<double>(usage.ru_maxrss) * 1024.0 / timed.n_bulk;
    c["effects"] = describe(e);
    c["dt"] = o.dt;
    c["gamma"] = o.prep_gamma;
    cases.push_back(std::move(c));
  }
  return cases;
}

}  // namespace

int main(int argc, char** argv) {
  Options o;
  try {
    const std::optional<Options> parsed = parse(argc, argv);
    if (!parsed) return 0;
    o = *parsed;
  } catch (const cl::UsageError& e) {
    std::fprintf(stderr, "dilatancy-bench: %s\n", e.what());
    return 2;
  }
  dilatancy::set_pair_loop(o.pair_loop);
  nlohmann::json out;
  out["engine"] = dilatancy::json::engine_json();
  out["kernel"] = kernel_isa();
  out["pair_loop"] = dilatancy::pair_loop_in_use();
  char gamma_text[32];
  std::snprintf(gamma_text, sizeof gamma_text, "%g", o.prep_gamma);
  out["workload"] = "sheared packing, P=2e-3, gamma_0,eff=" + std::string(gamma_text) + ", Omega/2pi=1e-4, dt=0.05, " +
                    (o.threads == 1 ? std::string("one core") : std::to_string(o.threads) + " threads");
  out["cases"] = nlohmann::json::array();
  try {
    for (double mu : o.mus) {
      std::fprintf(stderr, "dilatancy-bench: preparing N = %d, mu = %g ...\n", o.n, mu);
      for (nlohmann::json& c : run_case(o, mu)) out["cases"].push_back(std::move(c));
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "dilatancy-bench: %s\n", e.what());
    return 1;
  }
  std::printf("%s\n", out.dump(1).c_str());
  return 0;
}
