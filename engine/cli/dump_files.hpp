#pragma once
// dilatancy-run's --dump FILE, --dump-format json|lammps|vtu and --dump-every K: the files of
// one final frame or of a trajectory (dump.hpp for the formats), written whole or not at all.
// Each file is written to NAME.tmp as the run goes and renamed into place by commit(); a run
// that fails or is interrupted leaves none of them (the destructor removes the .tmp files).
//
//   format  without --dump-every             with --dump-every K
//   json    FILE: one object (dump_json)     FILE: one object a line (JSON Lines), a frame each
//   lammps  FILE (dump custom),              FILE and FILE.local, the frames one after the other
//           FILE.local (dump local)
//   vtu     FILE (disks),                    FILE: a .pvd collection of BASE_STEP.vtu and
//           FILE.contacts.vtu (.vtu dropped) BASE_STEP.contacts.vtu (BASE: FILE less .pvd)
#include <cstdio>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json_fwd.hpp>

#include "dilatancy/dump.hpp"
#include "dilatancy/simulation.hpp"

namespace dilatancy::cli {

class DumpFiles final : public StepObserver {
 public:
  // Throws UsageError (naming --dump) when FILE.tmp cannot be created: a typo fails before the
  // run, not after it.
  DumpFiles(std::string path, DumpFormat format, long long every);
  ~DumpFiles() override;
  DumpFiles(const DumpFiles&) = delete;
  DumpFiles& operator=(const DumpFiles&) = delete;

  // A frame of the trajectory (StepObserver; every > 0 only).
  void on_step(const State& s, const EffectSet& effects, const StepSettings& settings) override;
  // The final frame, as dump_json wrote it; not repeated when the trajectory has its step.
  void final_frame(const nlohmann::json& dump);
  // Renames every file into place. Throws std::runtime_error naming --dump.
  void commit();

 private:
  struct Output {
    std::string path, tmp;
    std::FILE* file = nullptr;
  };
  Output& open(const std::string& path);  // a new file (its .tmp), kept for commit()
  void write(Output& out, const std::string& text);
  void add(const Frame& f, const std::string* json_text);
  std::string frame_base(long long step) const;  // vtu trajectories: BASE_STEP

  std::string path_;
  DumpFormat format_;
  std::vector<std::unique_ptr<Output>> outputs_;
  std::vector<PvdEntry> pvd_;
  std::optional<long long> last_step_;
  bool committed_ = false;
};

}  // namespace dilatancy::cli
