#include "dump_files.hpp"

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <nlohmann/json.hpp>

#include "engine_json.hpp"
#include "flags.hpp"

namespace dilatancy::cli {

namespace {

bool ends_with(const std::string& s, const std::string& tail) {
  return s.size() > tail.size() && s.compare(s.size() - tail.size(), tail.size(), tail) == 0;
}

std::string base_name(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

[[noreturn]] void fail(const std::string& what) {
  throw std::runtime_error("--dump: " + what + ": " + std::strerror(errno));
}

}  // namespace

DumpFiles::DumpFiles(std::string path, DumpFormat format, long long every)
    : path_(std::move(path)), format_(format) {
  this->every = every;
  const std::string probe = path_ + ".tmp";
  std::FILE* f = std::fopen(probe.c_str(), "wb");
  if (!f) throw UsageError("--dump: cannot write '" + probe + "': " + std::strerror(errno));
  std::fclose(f);
  std::remove(probe.c_str());
  // The files that hold every frame are opened now; a vtu trajectory's frames come one by one.
  if (format_ == DumpFormat::lammps) {
    open(path_);
    open(path_ + ".local");
  } else if (format_ == DumpFormat::json) {
    open(path_);
  }
}

DumpFiles::~DumpFiles() {
  for (auto& out : outputs_) {
    if (out->file) std::fclose(out->file);
    if (!committed_) std::remove(out->tmp.c_str());
  }
}

DumpFiles::Output& DumpFiles::open(const std::string& path) {
  auto out = std::make_unique<Output>();
  out->path = path;
  out->tmp = path + ".tmp";
  out->file = std::fopen(out->tmp.c_str(), "wb");
  if (!out->file) fail("cannot write '" + out->tmp + "'");
  outputs_.push_back(std::move(out));
  return *outputs_.back();
}

void DumpFiles::write(Output& out, const std::string& text) {
  if (std::fwrite(text.data(), 1, text.size(), out.file) != text.size()) fail("cannot write '" + out.tmp + "'");
}

std::string DumpFiles::frame_base(long long step) const {
  const std::string base = ends_with(path_, ".pvd") ? path_.substr(0, path_.size() - 4) : path_;
  char digits[32];
  std::snprintf(digits, sizeof digits, "_%09lld", step);
  return base + digits;
}

void DumpFiles::add(const Frame& f, const std::string* json_text) {
  if (last_step_ && *last_step_ == f.step) return;
  last_step_ = f.step;
  switch (format_) {
    case DumpFormat::json:
      write(*outputs_[0], (json_text ? *json_text : json::dump_json(f).dump()) + "\n");
      break;
    case DumpFormat::lammps: {
      std::string atoms, local;
      append_lammps_atoms(atoms, f);
      append_lammps_local(local, f);
      write(*outputs_[0], atoms);
      write(*outputs_[1], local);
      break;
    }
    case DumpFormat::vtu: {
      const bool trajectory = every > 0;
      const std::string disks = trajectory ? frame_base(f.step) + ".vtu" : path_;
      const std::string contacts = vtu_contacts_path(disks);
      write(open(disks), vtu_disks(f));
      write(open(contacts), vtu_contacts(f));
      for (std::size_t k = outputs_.size() - 2; k < outputs_.size(); ++k) {  // one frame's files: closed now
        if (std::fclose(outputs_[k]->file) != 0) {
          outputs_[k]->file = nullptr;
          fail("cannot write '" + outputs_[k]->tmp + "'");
        }
        outputs_[k]->file = nullptr;
      }
      if (trajectory) pvd_.push_back({f.time, base_name(disks), base_name(contacts)});
      break;
    }
  }
}

void DumpFiles::on_step(const State& s, const EffectSet& effects, const StepSettings& settings) {
  if (last_step_ && *last_step_ == s.step) return;  // before capturing: it is the costly part
  add(capture_frame(s, effects, settings), nullptr);
}

void DumpFiles::final_frame(const nlohmann::json& dump) {
  if (format_ == DumpFormat::json) {
    const std::string text = dump.dump();
    const long long step = dump.at("step").get<long long>();
    if (last_step_ && *last_step_ == step) return;
    Frame f;
    f.step = step;
    add(f, &text);
    return;
  }
  add(json::frame_from_json(dump), nullptr);  // exact: dump_json keeps every bit
}

void DumpFiles::commit() {
  if (format_ == DumpFormat::vtu && every > 0) write(open(path_), pvd_collection(pvd_));
  for (auto& out : outputs_) {
    if (!out->file) continue;
    const bool ok = std::fflush(out->file) == 0;
    const bool closed = std::fclose(out->file) == 0;
    out->file = nullptr;
    if (!ok || !closed) fail("cannot write '" + out->tmp + "'");
  }
  for (auto& out : outputs_)
    if (std::rename(out->tmp.c_str(), out->path.c_str()) != 0)
      fail("cannot rename '" + out->tmp + "' to '" + out->path + "'");
  committed_ = true;
}

}  // namespace dilatancy::cli
