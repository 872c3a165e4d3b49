#pragma once
// Errors the engine reports. Both carry enough to tell the user what to change.
#include <concepts>
#include <initializer_list>
#include <iterator>
#include <stdexcept>
#include <string>
#include <string_view>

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

// Names joined for a message: "a, b, c".
template <class Names>
  requires requires(const Names& names) {
    { *std::begin(names) } -> std::convertible_to<std::string_view>;
  }
std::string name_list(const Names& names) {
  std::string out;
  for (std::string_view name : names) {
    if (!out.empty()) out += ", ";
    out += name;
  }
  return out;
}
inline std::string name_list(std::initializer_list<std::string_view> names) {
  return name_list<std::initializer_list<std::string_view>>(names);
}

// How every refusal of an unknown name lists the allowed ones, at every door (flags, scene
// files, REST): "known: a, b, c", or "known: none" where nothing is allowed.
template <class Names>
  requires requires(const Names& names) {
    { *std::begin(names) } -> std::convertible_to<std::string_view>;
  }
std::string known_names(const Names& names) {
  const std::string list = name_list(names);
  return "known: " + (list.empty() ? std::string("none") : list);
}
inline std::string known_names(std::initializer_list<std::string_view> names) {
  return known_names<std::initializer_list<std::string_view>>(names);
}

// A key no one asked for. `parent` is the dotted path of the object holding it ("" at the top,
// named `top` there). An empty key has no path of its own, so the object holding it is named;
// the key itself is quoted in the message either way. `known`: the allowed keys, joined
// (name_list); `kind` says what the key is ("query parameter").
inline InvalidParameter unknown_key(const std::string& parent, const std::string& key,
                                    const std::string& known, const std::string& top = "body",
                                    const std::string& kind = "key") {
  std::string quoted = "\"";
  for (char c : key) quoted += (c == '"' || c == '\\') ? std::string{'\\', c} : std::string{c};
  quoted += '"';
  std::string field = key.empty() ? (parent.empty() ? top : parent) : (parent.empty() ? key : parent + "." + key);
  return InvalidParameter(std::move(field), "unknown " + kind + " " + quoted + "; " + known_names({known}));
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
