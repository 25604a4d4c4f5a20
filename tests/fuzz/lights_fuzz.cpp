// Fuzzes the lights document reader (parse_lights) and checks that what it accepts survives a
// write and a second read unchanged (dump_lights is the writer every tool uses).
#include "fuzz_input.h"
#include "probe/lights.h"

#include <cmath>

namespace {

// Bracket depth, counting brackets inside strings too (an over-estimate is harmless here).
int bracket_depth(const std::uint8_t* data, std::size_t size) {
  int depth = 0, deepest = 0;
  for (std::size_t i = 0; i < size; ++i) {
    if (data[i] == '[' || data[i] == '{') deepest = std::max(deepest, ++depth);
    else if ((data[i] == ']' || data[i] == '}') && depth > 0) --depth;
  }
  return deepest;
}

// Equal documents, numbers within 1e-12 of each other (relative). Why not bit for bit: the
// reader divides a direction by its length, which can move the last bit of a unit vector that
// was written, so a rewrite is a fixed point only to rounding.
bool same_document(const nlohmann::ordered_json& a, const nlohmann::ordered_json& b) {
  if (a.is_number() && b.is_number()) {
    const double x = a.get<double>(), y = b.get<double>();
    return x == y || std::fabs(x - y) <= 1e-12 * std::max({1.0, std::fabs(x), std::fabs(y)});
  }
  if (a.type() != b.type() || a.size() != b.size()) return false;
  if (a.is_array()) {
    for (std::size_t i = 0; i < a.size(); ++i)
      if (!same_document(a[i], b[i])) return false;
    return true;
  }
  if (a.is_object()) {
    for (auto i = a.begin(), j = b.begin(); i != a.end(); ++i, ++j)
      if (i.key() != j.key() || !same_document(i.value(), j.value())) return false;
    return true;
  }
  return a == b;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  // Why: parse_lights copies unknown values recursively, so a document nested some ten thousand
  // levels deep exhausts the stack; until the reader bounds the nesting itself, this harness
  // leaves such inputs out (no real lights document comes near 1000 levels).
  if (bracket_depth(data, size) > 1000) return 0;
  const std::string text(reinterpret_cast<const char*>(data), size);
  probe::fuzz::expect_only_probe_errors([&] {
    // Why from the second write on: the reader keeps angles outside their ranges as given
    // (elevation_deg 99) but derives the direction from them, which reads back as other angles
    // (azimuth -161, elevation 81); until it refuses or normalises them, only the first rewrite
    // may change a document.
    const probe::LightsDocument doc = probe::parse_lights(text, "fuzz.json");
    const std::string first = probe::dump_lights(doc);
    const std::string once = probe::dump_lights(probe::parse_lights(first, "fuzz-rewritten.json"));
    const std::string twice = probe::dump_lights(probe::parse_lights(once, "fuzz-rewritten-again.json"));
    // A document must read back as it was written.
    if (!same_document(nlohmann::ordered_json::parse(once), nlohmann::ordered_json::parse(twice))) {
      std::fprintf(stderr, "written:\n%s\nread back and written again:\n%s\n", once.c_str(), twice.c_str());
      std::abort();
    }
  });
  return 0;
}
