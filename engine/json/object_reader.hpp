#pragma once
// One JSON object read strictly, the one reader behind every door that takes one: scene files,
// sweep and campaign specs, request bodies, query strings. A key it was not told of is refused
// naming its field and the known ones (known_names); each value's type, and range where it has
// one, is checked as it is read. Every error is an InvalidParameter naming the dotted path of
// the value at fault ("particles[2].x", "results[0].job_id"), which the REST routes answer as
// 400 {"error", "field"}.
#include <cstddef>
#include <initializer_list>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

namespace dilatancy::json {

// How errors name a value: "a number", "a boolean", "null", "an array", "an object", or the
// string itself ("the string \"abc\"", cut after 40 bytes). The reader's refusals show a number
// as written ("got 2.5") and describe anything else.
std::string describe_value(const nlohmann::json& v);

class ObjectReader {
 public:
  // Refuses `object` unless it is a JSON object whose keys are all in `known`. `path` is its
  // dotted path ("" at the top, where errors call it `top`: "body", "scene"); `kind` is what
  // errors call a key ("key", "query parameter"). The reader refers to `object`: it must
  // outlive the reader.
  ObjectReader(const nlohmann::json& object, std::string path, std::initializer_list<std::string_view> known,
               std::string top = "body", std::string_view kind = "key");
  ObjectReader(const nlohmann::json& object, std::string path, const std::vector<std::string>& known,
               std::string top = "body", std::string_view kind = "key");

  const nlohmann::json& object() const { return j_; }
  bool has(std::string_view key) const { return j_.contains(key); }
  const nlohmann::json* find(std::string_view key) const;  // nullptr when absent
  std::string field(std::string_view key) const;           // the key's dotted path

  // The value at `key`; absent: InvalidParameter(field(key), why).
  const nlohmann::json& required(std::string_view key, std::string_view why = "is required") const;

  // Typed values: required ones throw when absent, optional ones are nullopt then; any value of
  // the wrong type or outside its range throws.
  double number(std::string_view key) const;
  std::optional<double> optional_number(std::string_view key) const;
  // A number or null (the engine writes a non-finite value as null); absent: nullopt, unless
  // `required`. Null is nullopt too.
  std::optional<double> nullable_number(std::string_view key, bool required = false) const;
  // An array of numbers of at most max_size elements, each finite.
  std::vector<double> finite_numbers(std::string_view key, std::size_t max_size) const;
  // An integer in [lo, hi]; a whole number written as a decimal counts (5.0 is 5).
  long long integer(std::string_view key, long long lo, long long hi) const;
  std::optional<long long> optional_integer(std::string_view key, long long lo, long long hi) const;
  // An integer in [lo, hi] written as one (5.0 is refused): the ids and attempts the server
  // handed out, which come back as they went.
  long long exact_integer(std::string_view key, long long lo, long long hi) const;
  // A string of 1 to max_bytes bytes.
  std::string text(std::string_view key, std::size_t max_bytes) const;
  std::optional<std::string> optional_text(std::string_view key) const;  // any string
  bool boolean(std::string_view key) const;
  std::optional<bool> optional_boolean(std::string_view key) const;
  const nlohmann::json& object(std::string_view key) const;  // a required object

 private:
  void check(const std::vector<std::string_view>& known, std::string_view kind) const;

  const nlohmann::json& j_;
  std::string path_, top_;
};

}  // namespace dilatancy::json
