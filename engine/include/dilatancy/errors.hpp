#pragma once
// Errors the engine reports. Both carry enough to tell the user what to change.
#include <stdexcept>
#include <string>

namespace dilatancy {

// A parameter, flag or scene field outside its allowed range. `field` is the JSON key
// (equal to the CLI flag name), so every door (CLI, scene file, REST) can point at it.
class InvalidParameter : public std::runtime_error {
 public:
  InvalidParameter(std::string field, const std::string& message)
      : std::runtime_error(field + ": " + message), field_(std::move(field)) {}
  const std::string& field() const noexcept { return field_; }

 private:
  std::string field_;
};

// A key no one asked for. `parent` is the dotted path of the object holding it ("" at the top,
// named `top` there). An empty key has no path of its own, so the object holding it is named;
// the key itself is quoted in the message either way.
inline InvalidParameter unknown_key(const std::string& parent, const std::string& key,
                                    const std::string& known, const std::string& top = "body") {
  std::string quoted = "\"";
  for (char c : key) quoted += (c == '"' || c == '\\') ? std::string{'\\', c} : std::string{c};
  quoted += '"';
  std::string field = key.empty() ? (parent.empty() ? top : parent) : (parent.empty() ? key : parent + "." + key);
  return InvalidParameter(std::move(field), "unknown key " + quoted + (known.empty() ? "" : "; known: " + known));
}

// The integration went wrong (NaN, runaway overlap, energy blow-up). Reported instead of numbers.
class UnstableRun : public std::runtime_error {
 public:
  UnstableRun(const std::string& what, long long step)
      : std::runtime_error("unstable: " + what + " at step " + std::to_string(step)), step_(step) {}
  long long step() const noexcept { return step_; }

 private:
  long long step_;
};

// The caller asked the run to stop (a cancelled job).
class Cancelled : public std::runtime_error {
 public:
  Cancelled() : std::runtime_error("cancelled") {}
};

}  // namespace dilatancy
