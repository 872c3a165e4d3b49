// dilatancy-run: runs the paper's protocol (parameters from a preset and flags, or a protocol
// scene file) or an explicit scene, and prints the result as one JSON document on stdout.
//
// Exit codes: 0 done; 2 bad input (flags, parameters, unreadable or malformed scene file);
// 3 unstable run; 130 interrupted (Ctrl-C during a protocol run); 1 anything else.
// On failure nothing is written to --output or --dump.
#include <cmath>
#include <signal.h>
#include <unistd.h>

#include <cerrno>
#include <chrono>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <memory>
#include <new>
#include <optional>
#include <string>
#include <utility>
#include <variant>

#include <nlohmann/json.hpp>

#include "dilatancy/checkpoint.hpp"
#include "dilatancy/engine.hpp"
#include "dilatancy/presets.hpp"
#include "batch_json.hpp"
#include "dump_files.hpp"
#include "engine_json.hpp"
#include "flags.hpp"
#include "progress.hpp"

namespace {

using dilatancy::InvalidParameter;
namespace cli = dilatancy::cli;
namespace dj = dilatancy::json;

volatile std::sig_atomic_t g_interrupted = 0;

extern "C" void on_interrupt(int) { g_interrupted = 1; }

// The first Ctrl-C asks the protocol to stop at its next progress report (so no partial file
// is left); SA_RESETHAND makes a second one kill the process at once. With --checkpoint,
// SIGTERM too (Slurm's time limit, scancel): the run writes a checkpoint and stops.
void catch_first_interrupt(bool sigterm_too = false) {
  struct sigaction sa {};
  sa.sa_handler = on_interrupt;
  sa.sa_flags = SA_RESETHAND;
  sigemptyset(&sa.sa_mask);
  sigaction(SIGINT, &sa, nullptr);
  if (sigterm_too) sigaction(SIGTERM, &sa, nullptr);
}

// Stopped by a signal after writing a checkpoint: exit code 130, with where to resume from.
class InterruptedAfterCheckpoint : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct FileCloser {
  void operator()(std::FILE* f) const { std::fclose(f); }
};
using File = std::unique_ptr<std::FILE, FileCloser>;

std::string read_scene_text(const std::string& path, const std::string& field = "scene") {
  File f(std::fopen(path.c_str(), "rb"));
  if (!f) throw InvalidParameter(field, "cannot open '" + path + "': " + std::strerror(errno));
  std::string text;
  char buf[1 << 16];
  std::size_t got;
  while ((got = std::fread(buf, 1, sizeof buf, f.get())) > 0) {
    text.append(buf, got);
    if (text.size() > dj::kMaxTextBytes)  // read no further than the limit: it may be a pipe
      throw InvalidParameter(field, "'" + path + "' is larger than 256 MiB");
  }
  if (std::ferror(f.get()))  // e.g. a directory: EISDIR
    throw InvalidParameter(field, "cannot read '" + path + "': " + std::strerror(errno));
  return text;
}

// A file written whole or not at all: the text goes to PATH.tmp, which is renamed to PATH.
// The path is tried when the flag is read, so a typo fails before a long run, not after it.
class StagedFile {
 public:
  StagedFile(std::string path, std::string flag)
      : path_(std::move(path)), tmp_(path_ + ".tmp"), flag_(std::move(flag)) {
    File probe(std::fopen(tmp_.c_str(), "wb"));
    if (!probe) throw cli::UsageError(flag_ + ": cannot write '" + tmp_ + "': " + std::strerror(errno));
    probe.reset();
    std::remove(tmp_.c_str());
  }
  ~StagedFile() {
    if (written_ && !committed_) std::remove(tmp_.c_str());
  }
  StagedFile(const StagedFile&) = delete;
  StagedFile& operator=(const StagedFile&) = delete;

  void write(const std::string& text) {
    File f(std::fopen(tmp_.c_str(), "wb"));
    if (!f) fail("cannot write '" + tmp_ + "'");
    written_ = true;
    const bool ok = std::fwrite(text.data(), 1, text.size(), f.get()) == text.size() &&
                    std::fflush(f.get()) == 0;
    const int err = errno;
    if (std::fclose(f.release()) != 0 || !ok) {
      errno = ok ? errno : err;
      fail("cannot write '" + tmp_ + "'");
    }
  }
  void commit() {
    if (std::rename(tmp_.c_str(), path_.c_str()) != 0) fail("cannot rename '" + tmp_ + "' to '" + path_ + "'");
    committed_ = true;
  }

 private:
  [[noreturn]] void fail(const std::string& what) const {
    throw std::runtime_error(flag_ + ": " + what + ": " + std::strerror(errno));
  }
  std::string path_, tmp_, flag_;
  bool written_ = false, committed_ = false;
};

void write_stdout(const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), stdout) != text.size() || std::fflush(stdout) != 0)
    throw std::runtime_error(std::string("cannot write the result to stdout: ") + std::strerror(errno));
}

std::string seconds(double s) {
  char buf[32];
  std::snprintf(buf, sizeof buf, "%.3g s", s);
  return buf;
}

struct RunOutput {
  nlohmann::json result, dump;
};

// --checkpoint, --checkpoint-every and --resume of a protocol run.
struct Checkpointing {
  std::optional<std::string> path;  // --checkpoint
  double every_s = 300;
  std::optional<dilatancy::ProtocolCheckpoint> resume;  // --resume, read and checked
  std::string resume_path;
};

// --resume FILE: read, decoded and checked against the run's parameters before anything runs;
// any reason to refuse it is an error of --resume (exit code 2).
dilatancy::ProtocolCheckpoint load_resume(const std::string& path, const dilatancy::ProtocolParams& params,
                                          std::string& note) {
  try {
    dilatancy::ProtocolCheckpoint c = dilatancy::read_checkpoint_file(path);
    dilatancy::check_resumable(c, params, &note);
    return c;
  } catch (const dilatancy::CheckpointError& e) {
    throw InvalidParameter("--resume", "'" + path + "' refused: " + e.what());
  }
}

RunOutput run_protocol(const dilatancy::ProtocolParams& params, cli::DumpFiles* dump_files,
                       cli::ProgressReporter& progress, int threads, const Checkpointing& ckp = {}) {
  if (ckp.resume)
    progress.note("protocol: n=" + std::to_string(params.n) + "; resuming from " + ckp.resume_path + " (" +
                  ckp.resume->where() + ")...");
  else
    progress.note("protocol: n=" + std::to_string(params.n) + ", " +
                  std::to_string(params.transient_cycles + params.measured_cycles) +
                  " cycles; growth...");
  catch_first_interrupt(ckp.path.has_value());
  dilatancy::RunControl control;
  // With --checkpoint a signal is answered at the next safe point, by a checkpoint.
  control.progress = [&](const dilatancy::ProtocolProgress& p) {
    progress.update(p);
    return ckp.path || g_interrupted == 0;
  };
  control.resume = ckp.resume ? &*ckp.resume : nullptr;
  control.observer = dump_files;  // --dump-every: a trajectory's frames
  control.threads = threads;
  control.test = dilatancy::test_hooks_from_environment();  // tests only: DILATANCY_TEST_*
  using Clock = std::chrono::steady_clock;
  Clock::time_point last = Clock::now();
  std::string written;  // where the last checkpoint written stands
  if (ckp.path) {
    control.checkpoint_due = [&] {
      return g_interrupted != 0 || std::chrono::duration<double>(Clock::now() - last).count() >= ckp.every_s;
    };
    control.checkpoint = [&](const dilatancy::ProtocolCheckpoint& c) {
      try {
        dilatancy::write_file_atomically(*ckp.path, dilatancy::encode_checkpoint(c));
        written = c.where();
      } catch (const std::exception& e) {
        // A checkpoint that cannot be written is no reason to lose the run: said, and retried.
        progress.note(std::string("--checkpoint: ") + e.what() + "; the run goes on");
      }
      last = Clock::now();
      if (g_interrupted == 0) return true;
      throw InterruptedAfterCheckpoint(
          written.empty() ? "interrupted; no checkpoint could be written to " + *ckp.path
                          : "interrupted; checkpoint written to " + *ckp.path + " (" + written +
                                "): go on with --resume " + *ckp.path);
    };
  }
  const dilatancy::ProtocolResult r = dilatancy::run_protocol(params, control);
  std::signal(SIGINT, SIG_DFL);
  if (ckp.path) std::signal(SIGTERM, SIG_DFL);
  progress.note("done: " + std::to_string(r.steps) + " steps in " + seconds(r.wall_time_s));
  RunOutput out{dj::to_json(r), nullptr};
  if (dump_files) out.dump = dj::dump_json(r.final_state, r.shear_effects, r.final_settings);
  return out;
}

RunOutput run_scene(const dilatancy::Scene& scene, cli::DumpFiles* dump_files, cli::ProgressReporter& progress) {
  progress.note("scene: " + std::to_string(scene.particles.size()) + " disks, " +
                std::to_string(scene.steps) + " steps...");
  const dilatancy::SceneResult r = dilatancy::run_scene(scene, dump_files);  // a trajectory's frames
  progress.note("done: " + std::to_string(r.final.state.step) + " steps in " + seconds(r.wall_time_s));
  RunOutput out{dj::to_json(r), nullptr};
  if (dump_files) out.dump = dj::dump_json(r.final.state, r.final.effects, r.final.settings);
  return out;
}

// {"presets": [{"name", "description", "params": {every ParamSpec key: value}, "seconds_per_job",
// "measured_error", "error_basis"}]} (as GET /api/presets)
nlohmann::json presets_json() {
  nlohmann::json list = nlohmann::json::array();
  for (const dilatancy::Preset& p : dilatancy::presets())
    list.push_back({{"name", p.name},
                    {"description", p.description},
                    {"params", dj::to_json(dilatancy::preset_params(p.name))},
                    {"seconds_per_job", p.seconds_per_job > 0 ? nlohmann::json(p.seconds_per_job) : nlohmann::json()},
                    {"measured_error", std::isfinite(p.measured_error) ? nlohmann::json(p.measured_error) : nlohmann::json()},
                    {"error_basis", p.error_basis}});
  nlohmann::json out = nlohmann::json::object();
  out["presets"] = std::move(list);
  return out;
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

std::string host_name() {
  char buf[256] = {};
  if (::gethostname(buf, sizeof buf - 1) != 0) return "unknown";
  return buf;
}

// The jobs of an offline batch, one after the other; their results and failures written to
// --out all at once at the end. Ctrl-C stops the batch and writes nothing.
int run_batch(const cli::Options& opt) {
  const dj::Batch batch = dj::batch_from_json(dj::parse(read_scene_text(*opt.batch, "--batch"), "batch"));
  StagedFile out(*opt.out, "--out");
  cli::ProgressReporter progress(!opt.quiet);
  const std::string host = host_name();
  nlohmann::json results = nlohmann::json::array(), failures = nlohmann::json::array();
  catch_first_interrupt();
  const dilatancy::TestHooks test_hooks = dilatancy::test_hooks_from_environment();  // tests only
  for (std::size_t i = 0; i < batch.jobs.size(); ++i) {
    const dj::BatchJob& job = batch.jobs[i];
    progress.note("job " + std::to_string(job.job_id) + " (" + std::to_string(i + 1) + " of " +
                  std::to_string(batch.jobs.size()) + ")");
    const double started_at = unix_now();
    try {
      dilatancy::RunControl control;
      control.progress = [&](const dilatancy::ProtocolProgress& p) {
        progress.update(p);
        return g_interrupted == 0;
      };
      control.threads = opt.threads;
      control.test = test_hooks;
      const dilatancy::ProtocolResult r = dilatancy::run_protocol(job.params, control);
      results.push_back(dj::batch_result_json(job, r, host, started_at, unix_now()));
    } catch (const dilatancy::Cancelled&) {
      throw;
    } catch (const InvalidParameter& e) {
      failures.push_back(dj::batch_failure_json(job, e, false));
    } catch (const dilatancy::UnstableRun& e) {
      failures.push_back(dj::batch_failure_json(job, e, false));  // the same on every machine
    } catch (const std::exception& e) {
      failures.push_back(dj::batch_failure_json(job, e, true));
    }
  }
  std::signal(SIGINT, SIG_DFL);
  progress.note("batch done: " + std::to_string(results.size()) + " results, " + std::to_string(failures.size()) +
                " failures");
  out.write(dj::batch_results_json(batch.export_id, std::move(results), std::move(failures)).dump() + "\n");
  out.commit();
  return 0;
}

int run(int argc, char** argv) {
  const cli::Options opt = cli::parse_flags(argc, argv);
  if (opt.help) {
    write_stdout(opt.help_text);
    return 0;
  }
  if (opt.version) {
    const dilatancy::BuildInfo& b = dilatancy::build_info();
    write_stdout("dilatancy-run " + b.version + " (git " + b.git_commit + ", " + b.build_type + ")\n");
    return 0;
  }
  if (opt.list_presets) {
    write_stdout(presets_json().dump() + "\n");
    return 0;
  }

  if (opt.batch) return run_batch(opt);

  std::optional<dj::SceneFile> scene;
  if (opt.scene) scene = dj::scene_file_from_json(dj::parse(read_scene_text(*opt.scene), "scene"));
  std::optional<StagedFile> output;
  std::optional<cli::DumpFiles> dump;
  if (opt.output) output.emplace(*opt.output, "--output");
  if (opt.dump) dump.emplace(*opt.dump, opt.dump_format, opt.dump_every);

  const auto* protocol = scene ? std::get_if<dilatancy::ProtocolParams>(&*scene) : &opt.params;
  Checkpointing ckp;
  std::string resume_note;
  if (opt.checkpoint || opt.resume) {
    if (!protocol)
      throw cli::UsageError("--checkpoint and --resume are for protocol runs; " + *opt.scene +
                            " is an explicit scene");
    if (opt.resume) {
      ckp.resume = load_resume(*opt.resume, *protocol, resume_note);
      ckp.resume_path = *opt.resume;
    }
    if (opt.checkpoint) {
      StagedFile probe(*opt.checkpoint, "--checkpoint");  // fails now, not at the first checkpoint
      ckp.path = *opt.checkpoint;
      ckp.every_s = opt.checkpoint_every_s;
    }
  }

  RunOutput out;
  {
    cli::ProgressReporter progress(!opt.quiet);
    if (!resume_note.empty()) progress.note("--resume: " + resume_note);
    if (protocol) out = run_protocol(*protocol, dump ? &*dump : nullptr, progress, opt.threads, ckp);
    else out = run_scene(std::get<dilatancy::Scene>(*scene), dump ? &*dump : nullptr, progress);
  }

  // Everything is written before anything is renamed, so a failure leaves no result behind.
  const std::string text = out.result.dump() + "\n";
  if (dump) dump->final_frame(out.dump);
  if (output) output->write(text);
  else write_stdout(text);
  if (dump) dump->commit();
  if (output) output->commit();
  return 0;
}

// Messages may quote a scene file's keys; control characters must not reach the terminal.
void report(const std::string& message) {
  std::string clean = message;
  for (char& c : clean)
    if (static_cast<unsigned char>(c) < 0x20 || c == 0x7f) c = '?';
  std::fprintf(stderr, "dilatancy-run: %s\n", clean.c_str());
}

}  // namespace

int main(int argc, char** argv) {
  std::signal(SIGPIPE, SIG_IGN);  // a closed stdout is reported as a write error, not a kill
  try {
    return run(argc, argv);
  } catch (const cli::UsageError& e) {
    report(e.what());
    return 2;
  } catch (const InvalidParameter& e) {
    report(e.what());
    return 2;
  } catch (const dilatancy::UnstableRun& e) {
    report(e.what());  // "unstable: … at step N"
    return 3;
  } catch (const dilatancy::Cancelled&) {
    report("interrupted");
    return 130;
  } catch (const InterruptedAfterCheckpoint& e) {
    report(e.what());
    return 130;
  } catch (const std::bad_alloc&) {
    report("out of memory");
    return 1;
  } catch (const std::exception& e) {
    report(e.what());
    return 1;
  } catch (...) {
    report("unknown error");
    return 1;
  }
}
