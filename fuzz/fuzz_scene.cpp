// libFuzzer target: bytes → dilatancy::json::parse → scene_file_from_json (CLI and scene files).
// Documented outcome for bad input: InvalidParameter. Anything else — another exception type, a
// crash, a sanitizer report, a timeout or an out-of-memory — is a finding.
#include <cstddef>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <exception>
#include <string_view>
#include <typeinfo>

#include <nlohmann/json.hpp>

#include "dilatancy/errors.hpp"
#include "engine_json.hpp"

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  const std::string_view text(reinterpret_cast<const char*>(data), size);
  try {
    const nlohmann::json j = dilatancy::json::parse(text, "scene");
    (void)dilatancy::json::scene_file_from_json(j);  // validates fully; never runs the engine
  } catch (const dilatancy::InvalidParameter&) {
    // The documented error. (Its field may be empty: {"": 1} is refused as the unknown key "".)
  } catch (const std::exception& e) {
    std::fprintf(stderr, "unexpected exception %s: %s\n", typeid(e).name(), e.what());
    std::abort();
  } catch (...) {
    std::fprintf(stderr, "unexpected exception of a non-std type\n");
    std::abort();
  }
  return 0;
}
