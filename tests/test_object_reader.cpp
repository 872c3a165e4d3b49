// The strict JSON-object reader every door shares (engine/json/object_reader.hpp) and the one
// "known: a, b" helper of the refusals (engine/include/dilatancy/errors.hpp).
#include <functional>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "dilatancy/errors.hpp"
#include "object_reader.hpp"

namespace dilatancy::json {
namespace {

using Json = nlohmann::json;

// The refusal f throws: "field: message"; "(no error)" when it accepts.
std::string refusal(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.what();
  }
  return "(no error)";
}

std::string field_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const InvalidParameter& e) {
    return e.field();
  }
  return "(no error)";
}

TEST(KnownNames, OneSpellingForEveryList) {
  EXPECT_EQ(known_names({"a", "b", "c"}), "known: a, b, c");
  EXPECT_EQ(known_names(std::vector<std::string>{"x"}), "known: x");
  EXPECT_EQ(known_names(std::vector<std::string>{}), "known: none");
  EXPECT_EQ(name_list({"queued", "done"}), "queued, done");
  EXPECT_EQ(unknown_key("", "colour", "a, b").what(), std::string("colour: unknown key \"colour\"; known: a, b"));
  EXPECT_EQ(unknown_key("study", "x", "").what(), std::string("study.x: unknown key \"x\"; known: none"));
}

TEST(ObjectReader, RefusesUnknownKeysNamingTheFieldAndTheKnownOnes) {
  const Json body = {{"name", "x"}, {"colour", 3}};
  EXPECT_EQ(refusal([&] { ObjectReader(body, "", {"name", "seeds"}); }),
            "colour: unknown key \"colour\"; known: name, seeds");
  EXPECT_EQ(refusal([&] { ObjectReader(body, "params", {"name"}); }),
            "params.colour: unknown key \"colour\"; known: name");
  EXPECT_EQ(refusal([&] { ObjectReader(body, "", std::vector<std::string>{"name"}, "body", "query parameter"); }),
            "colour: unknown query parameter \"colour\"; known: name");
  EXPECT_EQ(refusal([&] { ObjectReader(Json{{"a", 1}}, "", {}); }), "a: unknown key \"a\"; known: none");
  // An empty key has no path of its own: the object holding it is named.
  EXPECT_EQ(field_of([&] { ObjectReader(Json{{"", 1}}, "", {"a"}); }), "body");
  EXPECT_EQ(field_of([&] { ObjectReader(Json{{"", 1}}, "", {"a"}, "scene"); }), "scene");
  EXPECT_EQ(field_of([&] { ObjectReader(Json{{"", 1}}, "particles[2]", {"a"}); }), "particles[2]");
  EXPECT_EQ(field_of([&] { ObjectReader(Json{{"a", 1}}, "", {"a"}); }), "(no error)");
}

TEST(ObjectReader, RefusesWhatIsNoObject) {
  EXPECT_EQ(refusal([] { ObjectReader(Json::array(), "", {"a"}); }), "body: must be a JSON object, got an array");
  EXPECT_EQ(refusal([] { ObjectReader(Json(5), "box", {"a"}, "scene"); }), "box: must be a JSON object, got 5");
  EXPECT_EQ(refusal([] { ObjectReader(Json("x"), "", {"a"}, "scene"); }),
            "scene: must be a JSON object, got the string \"x\"");
}

TEST(ObjectReader, TypedValuesNameTheirPath) {
  const Json j = {{"n", 5.0}, {"big", 1e300}, {"half", 2.5}, {"s", "abc"}, {"e", ""}, {"b", true},
                  {"o", Json::object()}, {"i", 7}, {"u", 18446744073709551615u}, {"neg", -3}};
  const ObjectReader r(j, "at", {"n", "big", "half", "s", "e", "b", "o", "i", "u", "neg"});
  EXPECT_EQ(r.field("n"), "at.n");
  EXPECT_EQ(r.number("n"), 5.0);
  EXPECT_EQ(r.optional_number("missing"), std::nullopt);
  EXPECT_EQ(refusal([&] { r.number("missing"); }), "at.missing: is required: a number");
  EXPECT_EQ(refusal([&] { r.number("s"); }), "at.s: must be a number, got the string \"abc\"");

  EXPECT_EQ(r.integer("n", 1, 10), 5);  // 5.0 is 5
  EXPECT_EQ(refusal([&] { r.integer("half", 1, 10); }), "at.half: must be an integer in [1, 10], got 2.5");
  EXPECT_EQ(refusal([&] { r.integer("big", 1, 10); }), "at.big: must be an integer in [1, 10], got 1e+300");
  EXPECT_EQ(refusal([&] { r.integer("missing", 1, 10); }), "at.missing: is required: an integer in [1, 10]");
  EXPECT_EQ(refusal([&] { r.integer("s", 1, 10); }), "at.s: must be an integer in [1, 10], got the string \"abc\"");
  EXPECT_EQ(r.optional_integer("missing", 1, 10), std::nullopt);

  EXPECT_EQ(r.exact_integer("i", 1, 10), 7);
  EXPECT_EQ(refusal([&] { r.exact_integer("n", 1, 10); }), "at.n: must be an integer in [1, 10], got 5.0");
  EXPECT_EQ(field_of([&] { r.exact_integer("u", 1, 10); }), "at.u");    // 2^64 − 1 does not wrap
  EXPECT_EQ(field_of([&] { r.exact_integer("neg", 1, 10); }), "at.neg");

  EXPECT_EQ(r.text("s", 3), "abc");
  EXPECT_EQ(refusal([&] { r.text("s", 2); }), "at.s: must be a string of 1 to 2 characters, got 3 characters");
  EXPECT_EQ(refusal([&] { r.text("e", 2); }), "at.e: must be a string of 1 to 2 characters, got 0 characters");
  EXPECT_EQ(refusal([&] { r.text("i", 2); }), "at.i: must be a string of 1 to 2 characters, got 7");
  EXPECT_EQ(refusal([&] { r.text("missing", 2); }), "at.missing: is required: a string of 1 to 2 characters");
  EXPECT_EQ(r.optional_text("e"), "");
  EXPECT_EQ(refusal([&] { r.optional_text("b"); }), "at.b: must be a string, got a boolean");

  EXPECT_TRUE(r.boolean("b"));
  EXPECT_EQ(refusal([&] { r.boolean("i"); }), "at.i: must be true or false, got 7");
  EXPECT_EQ(refusal([&] { r.boolean("missing"); }), "at.missing: is required: true or false");
  EXPECT_EQ(r.optional_boolean("missing"), std::nullopt);

  EXPECT_TRUE(r.object("o").is_object());
  EXPECT_EQ(refusal([&] { r.object("s"); }), "at.s: must be an object, got the string \"abc\"");
  EXPECT_EQ(refusal([&] { r.object("missing"); }), "at.missing: is required: an object");
  EXPECT_EQ(refusal([&] { r.required("missing", "is required without walls"); }),
            "at.missing: is required without walls");
  EXPECT_EQ(r.find("missing"), nullptr);
  EXPECT_EQ(r.find("i"), &j["i"]);
}

TEST(ObjectReader, DescribesLongStringsCutOnACharacter) {
  const std::string s = std::string(39, 'a') + "é" + "tail";  // é straddles byte 40
  EXPECT_EQ(describe_value(Json(s)), "the string \"" + std::string(39, 'a') + "...\"");
  EXPECT_EQ(describe_value(Json(nullptr)), "null");
}

}  // namespace
}  // namespace dilatancy::json
