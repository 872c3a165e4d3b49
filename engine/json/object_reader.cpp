#include "object_reader.hpp"

#include <cmath>

#include "dilatancy/errors.hpp"

namespace dilatancy::json {

using Json = nlohmann::json;

namespace {

std::string range_text(long long lo, long long hi) {
  return "an integer in [" + std::to_string(lo) + ", " + std::to_string(hi) + "]";
}

// What a refusal says it got: a number as written, anything else described.
std::string got(const Json& v) { return v.is_number() ? v.dump() : describe_value(v); }

bool in_range(const Json& v, long long lo, long long hi) {
  if (v.is_number_unsigned()) return hi >= 0 && v.get<std::uint64_t>() <= static_cast<std::uint64_t>(hi);
  const long long k = v.get<long long>();
  return k >= lo && k <= hi;
}

}  // namespace

std::string describe_value(const Json& v) {
  if (v.is_string()) {
    std::string s = v.get<std::string>();
    if (s.size() > 40) {
      std::size_t cut = 40;
      while (cut > 0 && (static_cast<unsigned char>(s[cut]) & 0xC0) == 0x80) --cut;  // UTF-8
      s = s.substr(0, cut) + "...";
    }
    return "the string " + Json(s).dump();
  }
  if (v.is_number()) return "a number";
  if (v.is_boolean()) return "a boolean";
  if (v.is_array()) return "an array";
  if (v.is_object()) return "an object";
  return v.type_name();  // "null", "binary"
}

ObjectReader::ObjectReader(const Json& object, std::string path, std::initializer_list<std::string_view> known,
                           std::string top, std::string_view kind)
    : j_(object), path_(std::move(path)), top_(std::move(top)) {
  check(std::vector<std::string_view>(known), kind);
}

ObjectReader::ObjectReader(const Json& object, std::string path, const std::vector<std::string>& known,
                           std::string top, std::string_view kind)
    : j_(object), path_(std::move(path)), top_(std::move(top)) {
  check(std::vector<std::string_view>(known.begin(), known.end()), kind);
}

void ObjectReader::check(const std::vector<std::string_view>& known, std::string_view kind) const {
  if (!j_.is_object())
    throw InvalidParameter(path_.empty() ? top_ : path_, "must be a JSON object, got " + got(j_));
  for (const auto& item : j_.items()) {
    bool ok = false;
    for (std::string_view k : known) ok = ok || item.key() == k;
    if (!ok) throw unknown_key(path_, item.key(), name_list(known), top_, std::string(kind));
  }
}

const Json* ObjectReader::find(std::string_view key) const {
  const auto it = j_.find(key);
  return it == j_.end() ? nullptr : &*it;
}

std::string ObjectReader::field(std::string_view key) const {
  return path_.empty() ? std::string(key) : path_ + "." + std::string(key);
}

const Json& ObjectReader::required(std::string_view key, std::string_view why) const {
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), std::string(why));
  return *v;
}

double ObjectReader::number(std::string_view key) const {
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), "is required: a number");
  if (!v->is_number()) throw InvalidParameter(field(key), "must be a number, got " + got(*v));
  return v->get<double>();
}

std::optional<double> ObjectReader::optional_number(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return number(key);
}

std::optional<double> ObjectReader::nullable_number(std::string_view key, bool required) const {
  const Json* v = find(key);
  if (!v) {
    if (required) throw InvalidParameter(field(key), "is required: a number or null");
    return std::nullopt;
  }
  if (v->is_null()) return std::nullopt;
  if (!v->is_number()) throw InvalidParameter(field(key), "must be a number or null, got " + got(*v));
  return v->get<double>();
}

std::vector<double> ObjectReader::finite_numbers(std::string_view key, std::size_t max_size) const {
  const std::string expected = "an array of at most " + std::to_string(max_size) + " finite numbers";
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), "is required: " + expected);
  if (!v->is_array() || v->size() > max_size)
    throw InvalidParameter(field(key), "must be " + expected + ", got " + got(*v));
  std::vector<double> out;
  out.reserve(v->size());
  for (const Json& x : *v) {
    if (!x.is_number() || !std::isfinite(x.get<double>()))
      throw InvalidParameter(field(key), "must be " + expected + ", got an element " + got(x));
    out.push_back(x.get<double>());
  }
  return out;
}

long long ObjectReader::integer(std::string_view key, long long lo, long long hi) const {
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), "is required: " + range_text(lo, hi));
  // As a double first: 5.0 is 5, and 2^64 − 1 cannot wrap around.
  const double d = v->is_number() ? v->get<double>() : NAN;
  if (!(d == std::floor(d) && d >= static_cast<double>(lo) && d <= static_cast<double>(hi)))
    throw InvalidParameter(field(key), "must be " + range_text(lo, hi) + ", got " + got(*v));
  return static_cast<long long>(d);
}

std::optional<long long> ObjectReader::optional_integer(std::string_view key, long long lo, long long hi) const {
  if (!has(key)) return std::nullopt;
  return integer(key, lo, hi);
}

long long ObjectReader::exact_integer(std::string_view key, long long lo, long long hi) const {
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), "is required: " + range_text(lo, hi));
  if (!v->is_number_integer() || !in_range(*v, lo, hi))
    throw InvalidParameter(field(key), "must be " + range_text(lo, hi) + ", got " + got(*v));
  return v->get<long long>();
}

std::string ObjectReader::text(std::string_view key, std::size_t max_bytes) const {
  const std::string expected = "a string of 1 to " + std::to_string(max_bytes) + " characters";
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), "is required: " + expected);
  if (!v->is_string()) throw InvalidParameter(field(key), "must be " + expected + ", got " + got(*v));
  const std::string& s = v->get_ref<const std::string&>();
  if (s.empty() || s.size() > max_bytes)
    throw InvalidParameter(field(key), "must be " + expected + ", got " + std::to_string(s.size()) + " characters");
  return s;
}

std::optional<std::string> ObjectReader::optional_text(std::string_view key) const {
  const Json* v = find(key);
  if (!v) return std::nullopt;
  if (!v->is_string()) throw InvalidParameter(field(key), "must be a string, got " + got(*v));
  return v->get<std::string>();
}

bool ObjectReader::boolean(std::string_view key) const {
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), "is required: true or false");
  if (!v->is_boolean()) throw InvalidParameter(field(key), "must be true or false, got " + got(*v));
  return v->get<bool>();
}

std::optional<bool> ObjectReader::optional_boolean(std::string_view key) const {
  if (!has(key)) return std::nullopt;
  return boolean(key);
}

const Json& ObjectReader::object(std::string_view key) const {
  const Json* v = find(key);
  if (!v) throw InvalidParameter(field(key), "is required: an object");
  if (!v->is_object()) throw InvalidParameter(field(key), "must be an object, got " + got(*v));
  return *v;
}

}  // namespace dilatancy::json
