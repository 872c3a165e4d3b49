#include "flags.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdio>
#include <set>
#include <utility>

#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"

namespace dilatancy::cli {

namespace {

enum class FlagKind { parameter, preset, file, toggle, seconds, dump_option };

struct Flag {
  std::string name;   // canonical: underscores, no leading dashes
  std::string typed;  // as given, for messages: "--transient-cycles"
  std::optional<std::string> inline_value;  // from --key=VALUE
};

Flag split_flag(std::string_view arg) {
  Flag f;
  const std::string_view body = arg.substr(2);
  const auto eq = body.find('=');
  const std::string_view name = body.substr(0, eq);
  f.typed = "--" + std::string(name);
  f.name = std::string(name);
  std::replace(f.name.begin(), f.name.end(), '-', '_');
  if (eq != std::string_view::npos) f.inline_value = std::string(body.substr(eq + 1));
  return f;
}

std::optional<FlagKind> kind_of(const std::string& name) {
  if (find_param(name)) return FlagKind::parameter;
  if (name == "preset") return FlagKind::preset;
  if (name == "dump_format" || name == "dump_every") return FlagKind::dump_option;
  if (name == "scene" || name == "dump" || name == "output" || name == "batch" || name == "out" ||
      name == "checkpoint" || name == "resume")
    return FlagKind::file;
  if (name == "checkpoint_every") return FlagKind::seconds;
  if (name == "quiet" || name == "help" || name == "version" || name == "list_presets")
    return FlagKind::toggle;
  return std::nullopt;
}

// InvalidParameter's what() is "field: message"; this is the message alone.
std::string message_of(const InvalidParameter& e) {
  const std::string what = e.what();
  return what.substr(std::min(what.size(), e.field().size() + 2));
}

std::string format_default(const ParamSpec& spec) {
  char buf[64];
  const double v = spec.get(ProtocolParams{});
  std::snprintf(buf, sizeof buf, spec.integer ? "%.0f" : "%g", v);
  return buf;
}

}  // namespace

std::optional<double> parse_finite_number(std::string_view text) {
  double value = 0;
  const char* end = text.data() + text.size();
  const auto [ptr, ec] = std::from_chars(text.data(), end, value);
  if (text.empty() || ec != std::errc{} || ptr != end || !std::isfinite(value)) return std::nullopt;
  return value;
}

Options parse_flags(int argc, const char* const* argv) {
  Options opt;
  // --help, --version and --list-presets answer whatever else is on the line.
  for (int i = 1; i < argc; ++i) {
    const std::string_view a = argv[i];
    if (a == "--help" || a == "-h") opt.help = true;
    if (a == "--version") opt.version = true;
    if (a == "--list-presets" || a == "--list_presets") opt.list_presets = true;
  }
  if (opt.help || opt.version || opt.list_presets) return opt;

  std::set<std::string> seen;
  // Parameter values are applied once the line is read, over the defaults or the preset, so
  // "--n 64 --preset draft" and "--preset draft --n 64" mean the same.
  std::vector<std::pair<Flag, double>> values;
  for (int i = 1; i < argc; ++i) {
    const std::string_view arg = argv[i];
    if (arg.size() < 3 || arg.substr(0, 2) != "--")
      throw UsageError("unexpected argument '" + std::string(arg) + "'; see --help");
    const Flag flag = split_flag(arg);
    const auto kind = kind_of(flag.name);
    if (!kind) throw UsageError("unknown flag " + flag.typed + "; see --help");
    if (!seen.insert(flag.name).second) throw UsageError(flag.typed + ": given more than once");

    if (*kind == FlagKind::toggle) {
      if (flag.inline_value) throw UsageError(flag.typed + ": takes no value");
      opt.quiet = true;  // the only toggle left once --help, --version, --list-presets are handled
      continue;
    }
    std::string value;
    if (flag.inline_value) {
      value = *flag.inline_value;
    } else if (i + 1 < argc) {
      value = argv[++i];
    } else {
      throw UsageError(flag.typed + ": needs a value");
    }

    if (*kind == FlagKind::file) {
      // "--output --quiet" is a forgotten file name far more often than a file called --quiet.
      if (value.empty() || value.rfind("--", 0) == 0)
        throw UsageError(flag.typed + ": needs a file name, got '" + value + "'");
      (flag.name == "scene"        ? opt.scene
       : flag.name == "dump"       ? opt.dump
       : flag.name == "batch"      ? opt.batch
       : flag.name == "out"        ? opt.out
       : flag.name == "checkpoint" ? opt.checkpoint
       : flag.name == "resume"     ? opt.resume
                                   : opt.output) = value;
      continue;
    }
    if (*kind == FlagKind::seconds) {
      const auto seconds = parse_finite_number(value);
      if (!seconds || *seconds <= 0 || *seconds > 1e9)
        throw InvalidParameter(flag.typed, "must be a number of seconds in (0, 1e9], got '" + value + "'");
      opt.checkpoint_every_s = *seconds;
      opt.checkpoint_every_given = true;
      continue;
    }
    if (*kind == FlagKind::preset) {
      opt.preset = value;
      continue;
    }
    if (*kind == FlagKind::dump_option) {
      if (flag.name == "dump_format") {
        const auto format = parse_dump_format(value);
        if (!format)
          throw InvalidParameter(flag.typed, std::string("must be ") + kDumpFormats + ", got '" + value + "'");
        opt.dump_format = *format;
        opt.dump_format_given = true;
      } else {
        const auto every = parse_finite_number(value);
        if (!every || *every < 1 || *every > 1e12 || std::floor(*every) != *every)
          throw InvalidParameter(flag.typed, "must be a whole number of steps in [1, 1e12], got '" + value + "'");
        opt.dump_every = static_cast<long long>(*every);
      }
      continue;
    }
    const auto number = parse_finite_number(value);
    if (!number) throw InvalidParameter(flag.typed, "must be a finite number, got '" + value + "'");
    opt.params_given.push_back(flag.name);
    values.emplace_back(flag, *number);
  }

  if (opt.batch || opt.out) {
    if (!opt.batch) throw UsageError("--out needs --batch FILE (the jobs whose results it holds)");
    if (!opt.out) throw UsageError("--batch needs --out RESULTS (where the results go)");
    if (opt.scene || opt.preset || !values.empty() || opt.dump || opt.output || opt.checkpoint || opt.resume ||
        opt.checkpoint_every_given)
      throw UsageError("--batch runs the batch's own parameters; it takes only --out and --quiet");
    if (opt.dump_format_given || opt.dump_every)
      throw UsageError("--batch runs the batch's own parameters; it takes only --out and --quiet");
    if (*opt.batch == *opt.out) throw UsageError("--batch and --out must name different files");
    return opt;
  }
  if (opt.scene && opt.preset)
    throw UsageError("--scene cannot be combined with --preset; put the parameters in the scene file");
  if (opt.scene && !opt.params_given.empty())
    throw UsageError("--scene cannot be combined with parameter flags (--" + opt.params_given.front() +
                     "); put the parameters in the scene file");
  if (opt.preset) {
    try {
      opt.params = preset_params(*opt.preset);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter("--preset", message_of(e));
    }
  }
  for (const auto& [flag, number] : values) {
    try {
      set_param(opt.params, flag.name, number);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter(flag.typed, message_of(e));
    }
  }
  if (opt.dump && opt.output && *opt.dump == *opt.output)
    throw UsageError("--dump and --output must name different files");
  if (!opt.dump && opt.dump_format_given)
    throw UsageError("--dump-format needs --dump FILE (where the dump goes)");
  if (!opt.dump && opt.dump_every)
    throw UsageError("--dump-every needs --dump FILE (where the trajectory goes)");
  if (opt.checkpoint_every_given && !opt.checkpoint)
    throw UsageError("--checkpoint-every needs --checkpoint FILE (where the checkpoints go)");
  for (const auto* f : {&opt.checkpoint, &opt.resume}) {
    const char* name = f == &opt.checkpoint ? "--checkpoint" : "--resume";
    if (*f && opt.output && **f == *opt.output) throw UsageError(std::string(name) + " and --output must name different files");
    if (*f && opt.dump && **f == *opt.dump) throw UsageError(std::string(name) + " and --dump must name different files");
  }
  if (!opt.scene) {
    try {
      validate(opt.params);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter("--" + e.field(), message_of(e));
    }
  }
  return opt;
}

std::string help_text() {
  std::string out =
      "usage: dilatancy-run [--preset NAME] [--KEY VALUE ...] [--dump FILE] [--output FILE] [--quiet]\n"
      "                     [--dump-format json|lammps|vtu] [--dump-every K]\n"
      "                     [--checkpoint FILE [--checkpoint-every SECONDS]] [--resume FILE]\n"
      "       dilatancy-run --scene FILE [--dump FILE [--dump-format F] [--dump-every K]] [--output FILE] [--quiet]\n"
      "       dilatancy-run --batch FILE --out RESULTS [--quiet]\n"
      "       dilatancy-run --help | --version | --list-presets\n"
      "\n"
      "Runs the protocol of Ishima & Hayakawa (2021): 2D frictional disks between particle\n"
      "walls at constant pressure under oscillatory shear, and prints the result as JSON on\n"
      "stdout. Units: d0 = m0 = kn = 1.\n"
      "\n"
      "Protocol parameters (--KEY VALUE or --KEY=VALUE; '-' and '_' are interchangeable):\n";
  for (const ParamSpec& spec : protocol_param_specs()) {
    out += "  --" + std::string(spec.key) + (spec.integer ? " N" : " X") + "\n      " +
           spec.description + "\n      default " + format_default(spec) + ", " +
           (spec.integer ? "integer in " : "in ") + format_range(spec) + "\n";
  }
  out +=
      "\n"
      "Presets (--preset NAME replaces the defaults above; parameter flags override it, wherever\n"
      "they stand; --list-presets prints every value):\n";
  for (const Preset& p : presets()) out += "  " + std::string(p.name) + "\n      " + p.description + "\n";
  out +=
      "\n"
      "Other flags:\n"
      "  --scene FILE   run a scene file: {\"protocol\": {...parameters...}} or an explicit\n"
      "                 scene (see engine/json/engine_json.hpp); not combined with --preset\n"
      "                 or parameter flags\n"
      "  --dump FILE    write the final configuration: every disk (id, kind, position,\n"
      "                 velocity, spin, diameter, force, torque) and contact (forces, sliding)\n"
      "  --dump-format json|lammps|vtu\n"
      "                 json (default): one JSON object (engine/json/engine_json.hpp);\n"
      "                 lammps: a LAMMPS text dump (dump custom: id type x y vx vy radius\n"
      "                 omegaz fx fy tqz) in FILE and the contacts as a dump local in\n"
      "                 FILE.local; vtu: VTK XML files for ParaView, the disks in FILE and the\n"
      "                 contacts in FILE.contacts.vtu (FILE's .vtu replaced)\n"
      "  --dump-every K a trajectory: a frame every K steps of the whole run (from step 0,\n"
      "                 growth and relaxation included) and the final one. json: one object\n"
      "                 a line; lammps: the frames one after the other in FILE and FILE.local;\n"
      "                 vtu: FILE is a ParaView collection (.pvd) of FILE_STEP.vtu and\n"
      "                 FILE_STEP.contacts.vtu (FILE's .pvd dropped). K in [1, 1e12]\n"
      "  --output FILE  write the result to FILE instead of stdout (nothing on failure)\n"
      "  --batch FILE   run the jobs of an offline batch (POST /api/offline/export) one after\n"
      "                 the other; --out RESULTS gets their results, all or nothing, for\n"
      "                 POST /api/offline/import (a job that fails is listed as a failure)\n"
      "  --checkpoint FILE\n"
      "                 write a checkpoint of a protocol run to FILE (atomically: FILE.tmp,\n"
      "                 fsync, rename) every --checkpoint-every seconds, and on SIGINT or\n"
      "                 SIGTERM, which then stop the run with exit code 130\n"
      "  --checkpoint-every SECONDS\n"
      "                 how often, in (0, 1e9]; default 300\n"
      "  --resume FILE  go on from a checkpoint: the result is the uninterrupted run's, bit\n"
      "                 for bit (wall_time_s counts both parts). The run's parameters (flags,\n"
      "                 preset or protocol scene) must be the checkpoint's, and its engine\n"
      "                 version this one; a damaged, truncated or mismatched checkpoint is\n"
      "                 refused (exit code 2) with the reason. May name the --checkpoint file\n"
      "  --quiet        no progress on stderr\n"
      "  --help         this text\n"
      "  --version      engine version, git commit and build type\n"
      "  --list-presets the presets as JSON on stdout:\n"
      "                 {\"presets\": [{\"name\", \"description\", \"params\": {every KEY: value}}]}\n"
      "\n"
      "Exit codes: 0 done; 1 other error; 2 bad input (flags, parameters, scene file);\n"
      "3 unstable run; 130 interrupted.\n";
  return out;
}

}  // namespace dilatancy::cli
