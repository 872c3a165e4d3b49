#include "flags.hpp"

#include <algorithm>
#include <cstdio>
#include <utility>

#include "command_line.hpp"
#include "dilatancy/errors.hpp"
#include "dilatancy/presets.hpp"
#include "dilatancy/protocol.hpp"
#include "flag_values.hpp"

namespace dilatancy::cli {

namespace {

namespace cl = dilatancy::command_line;

// InvalidParameter's what() is "field: message"; this is the message alone.
std::string message_of(const InvalidParameter& e) {
  const std::string what = e.what();
  return what.substr(std::min(what.size(), e.field().size() + 2));
}

std::string format_default(const ParamSpec& spec) {
  char buf[64];
  const double v = spec.get(ProtocolParams{});
  if (!spec.choices.empty()) return spec.choices[static_cast<std::size_t>(v)];
  std::snprintf(buf, sizeof buf, spec.integer ? "%.0f" : "%g", v);
  return buf;
}

// A flag's value: a choice's name (--normal_law hertz_material) or a number.
std::optional<double> flag_value(const ParamSpec& spec, const std::string& text) {
  for (const char* choice : spec.choices)
    if (text == choice) return choice_value(spec, text);
  return cl::parse_finite_number(text);
}

std::string choice_list(const ParamSpec& spec) {
  std::string out;
  for (std::size_t k = 0; k < spec.choices.size(); ++k)
    out += (k ? ", " : "") + std::string(spec.choices[k]) + " (" + std::to_string(k) + ")";
  return out;
}

// One parameter's value on its own, by the table (its range, integer or not); the checks
// between parameters wait for the whole line (dilatancy::validate).
CLI::Validator parameter_check(const ParamSpec& spec) {
  return CLI::Validator(
      [&spec](std::string& text) -> std::string {
        const auto value = flag_value(spec, text);
        if (!value && !spec.choices.empty()) return "must be one of " + choice_list(spec) + ", got '" + text + "'";
        if (!value)
          return std::string("must be ") + (spec.integer ? "an integer" : "a finite number") + " in " +
                 format_range(spec) + ", got '" + text + "'";
        ProtocolParams scratch;
        try {
          set_param(scratch, spec.key, *value);
        } catch (const InvalidParameter& e) {
          return message_of(e);
        }
        return "";
      },
      "");
}

CLI::Validator dump_format_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        return parse_dump_format(text) ? "" : std::string("must be ") + kDumpFormats + ", got '" + text + "'";
      },
      "");
}

CLI::Validator preset_check() {
  return CLI::Validator(
      [](std::string& text) -> std::string {
        try {
          preset_params(text);
        } catch (const InvalidParameter& e) {
          return message_of(e);
        }
        return "";
      },
      "");
}

const char* kDescription =
    "Runs the protocol of Ishima & Hayakawa (2021): 2D frictional disks between particle walls at "
    "constant pressure under oscillatory shear, and prints the result as JSON on stdout. Units: "
    "d0 = m0 = kn = 1.";

const char* kUsage =
    "dilatancy-run [--preset NAME] [--KEY VALUE ...] [--dump FILE] [--output FILE] [--quiet] [--threads T]\n"
    "                     [--dump-format json|lammps|vtu] [--dump-every K]\n"
    "                     [--checkpoint FILE [--checkpoint-every SECONDS]] [--resume FILE]\n"
    "       dilatancy-run --scene FILE [--dump FILE [--dump-format F] [--dump-every K]] [--output FILE] [--quiet]\n"
    "       dilatancy-run --batch FILE --out RESULTS [--quiet] [--threads T]\n"
    "       dilatancy-run --help | --version | --list-presets";

const char* kParameterGroup =
    "Protocol parameters (--KEY VALUE or --KEY=VALUE; '-' and '_' are interchangeable in every flag)";

std::string footer() {
  std::string out =
      "Presets (--preset NAME replaces the defaults above; parameter flags override it, wherever "
      "they stand; --list-presets prints every value):\n";
  for (const Preset& p : presets()) out += "  " + std::string(p.name) + "\n      " + p.description + "\n";
  out +=
      "\n"
      "Exit codes: 0 done; 1 other error; 2 bad input (flags, parameters, scene file);\n"
      "3 unstable run; 130 interrupted.";
  return out;
}

// A file flag: its value must be a file name (not empty, not a flag), kept in `target`.
CLI::Option* add_file(CLI::App& app, const std::string& name, std::optional<std::string>& target,
                      const std::string& description) {
  return app
      .add_option_function<std::string>(
          cl::both_spellings(name), [&target](const std::string& path) { target = path; }, description)
      ->check(cl::file_name())
      ->type_name("FILE");
}

}  // namespace

Options parse_flags(int argc, const char* const* argv) {
  Options opt;
  CLI::App app(kDescription, "dilatancy-run");
  cl::configure(app, kUsage);
  app.footer(footer());

  // Parameter values are applied once the line is read, over the defaults or the preset, so
  // "--n 64 --preset draft" and "--preset draft --n 64" mean the same.
  std::vector<std::pair<const ParamSpec*, double>> values;
  for (const ParamSpec& spec : protocol_param_specs()) {
    app.add_option_function<std::string>(
           cl::both_spellings(spec.key),
           [&values, &spec](const std::string& text) { values.emplace_back(&spec, *flag_value(spec, text)); },
           std::string(spec.description) + "; " +
               (spec.choices.empty() ? (spec.integer ? "an integer in " : "in ") + format_range(spec)
                                     : "one of " + choice_list(spec)))
        ->check(parameter_check(spec))
        ->type_name(spec.choices.empty() ? (spec.integer ? "N" : "X") : "NAME")
        ->default_str(format_default(spec))
        ->group(kParameterGroup);
  }

  const std::string other = "Other flags";
  app.add_option_function<std::string>(
         "--preset", [&opt](const std::string& name) { opt.preset = name; },
         "replace the defaults above with a named set (the presets below)")
      ->check(preset_check())
      ->type_name("NAME")
      ->group(other);
  add_file(app, "scene", opt.scene,
           "run a scene file: {\"protocol\": {...parameters...}} or an explicit scene (see "
           "engine/json/engine_json.hpp); not combined with --preset or parameter flags")
      ->group(other);
  add_file(app, "dump", opt.dump,
           "write the final configuration: every disk (id, kind, position, velocity, spin, diameter, "
           "force, torque) and contact (forces, sliding)")
      ->group(other);
  app.add_option_function<std::string>(
         cl::both_spellings("dump-format"),
         [&opt](const std::string& name) {
           opt.dump_format = *parse_dump_format(name);
           opt.dump_format_given = true;
         },
         "json (default): one JSON object (engine/json/engine_json.hpp); lammps: a LAMMPS text dump "
         "(dump custom: id type x y vx vy radius omegaz fx fy tqz) in FILE and the contacts as a dump "
         "local in FILE.local; vtu: VTK XML files for ParaView, the disks in FILE and the contacts in "
         "FILE.contacts.vtu (FILE's .vtu replaced)")
      ->check(dump_format_check())
      ->type_name("json|lammps|vtu")
      ->group(other);
  cl::add_number(app, cl::both_spellings("dump-every"), opt.dump_every,
                 {.min = 1, .max = 1e12, .integer = true, .what = "a whole number of steps"},
                 "a trajectory: a frame every K steps of the whole run (from step 0, growth and relaxation "
                 "included) and the final one. json: one object a line; lammps: the frames one after the "
                 "other in FILE and FILE.local; vtu: FILE is a ParaView collection (.pvd) of FILE_STEP.vtu "
                 "and FILE_STEP.contacts.vtu (FILE's .pvd dropped)")
      ->type_name("K")
      ->default_str("")
      ->group(other);
  add_file(app, "output", opt.output, "write the result to FILE instead of stdout (nothing on failure)")
      ->group(other);
  add_file(app, "batch", opt.batch,
           "run the jobs of an offline batch (POST /api/offline/export) one after the other; --out "
           "RESULTS gets their results, all or nothing, for POST /api/offline/import (a job that fails "
           "is listed as a failure)")
      ->group(other);
  add_file(app, "out", opt.out, "where --batch writes its results")->type_name("RESULTS")->group(other);
  add_file(app, "checkpoint", opt.checkpoint,
           "write a checkpoint of a protocol run to FILE (atomically: FILE.tmp, fsync, rename) every "
           "--checkpoint-every seconds, and on SIGINT or SIGTERM, which then stop the run with exit code 130")
      ->group(other);
  const CLI::Option* checkpoint_every =
      cl::add_number(app, cl::both_spellings("checkpoint-every"), opt.checkpoint_every_s,
                     {.min = 0, .max = 1e9, .min_exclusive = true, .what = "a number of seconds"},
                     "how often --checkpoint writes")
          ->type_name("SECONDS")
          ->group(other);
  add_file(app, "resume", opt.resume,
           "go on from a checkpoint: the result is the uninterrupted run's, bit for bit (wall_time_s "
           "counts both parts). The run's parameters (flags, preset or protocol scene) must be the "
           "checkpoint's, and its engine version this one; a damaged, truncated or mismatched "
           "checkpoint is refused (exit code 2) with the reason. May name the --checkpoint file")
      ->group(other);
  cl::add_number(app, "--threads", opt.threads,
                 {.min = 1, .max = dilatancy::kMaxThreads, .integer = true},
                 "run a protocol's steps (growth, relaxation, shear) on T threads: the same bits for "
                 "the same T; other counts agree to round-off, and a chaotic packing then takes "
                 "another path, as a new seed would. Fewer where N is small (1000 disks a thread at "
                 "least); the result's \"threads\" says how many ran")
      ->type_name("T")
      ->group(other);
  app.add_flag("--quiet", opt.quiet, "no progress on stderr")->group(other);
  const CLI::Option* version = app.add_flag("--version")->description("engine version, git commit and build type")->group(other);
  const CLI::Option* list_presets =
      app.add_flag(cl::both_spellings("list-presets"))
          ->description("the presets as JSON on stdout: {\"presets\": [{\"name\", \"description\", \"params\": "
                        "{every KEY: value}}]}")
          ->group(other);
  app.set_help_flag("-h,--help", "this text")->group(other);  // declared again: listed last

  const cl::Parsed parsed = cl::parse(app, argc, argv, {version, list_presets});
  if (parsed.answered) {
    opt.help = parsed.help;
    opt.help_text = parsed.help_text;
    opt.version = version->count() > 0;
    opt.list_presets = list_presets->count() > 0;
    return opt;
  }
  opt.checkpoint_every_given = checkpoint_every->count() > 0;
  for (const auto& [spec, value] : values) opt.params_given.push_back(spec->key);

  if (opt.batch || opt.out) {
    if (!opt.batch) throw UsageError("--out needs --batch FILE (the jobs whose results it holds)");
    if (!opt.out) throw UsageError("--batch needs --out RESULTS (where the results go)");
    if (opt.scene || opt.preset || !values.empty() || opt.dump || opt.output || opt.checkpoint || opt.resume ||
        opt.checkpoint_every_given || opt.dump_format_given || opt.dump_every)
      throw UsageError("--batch runs the batch's own parameters; it takes only --out and --quiet");
    if (*opt.batch == *opt.out) throw UsageError("--batch and --out must name different files");
    return opt;
  }
  if (opt.scene && opt.preset)
    throw UsageError("--scene cannot be combined with --preset; put the parameters in the scene file");
  if (opt.scene && !opt.params_given.empty())
    throw UsageError("--scene cannot be combined with parameter flags (--" + opt.params_given.front() +
                     "); put the parameters in the scene file");
  if (opt.preset) opt.params = preset_params(*opt.preset);  // known: checked while reading
  for (const auto& [spec, value] : values) {
    try {
      set_param(opt.params, spec->key, value);
    } catch (const InvalidParameter& e) {
      throw InvalidParameter("--" + std::string(spec->key), message_of(e));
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

}  // namespace dilatancy::cli
