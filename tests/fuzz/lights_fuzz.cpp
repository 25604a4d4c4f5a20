// Fuzzes the lights document reader (parse_lights) and checks that what it accepts survives a
// write and a second read unchanged (dump_lights is the writer every tool uses).
#include "fuzz_input.h"
#include "probe/photometry/lights.h"

#include <cmath>

namespace {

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
  const std::string text(reinterpret_cast<const char*>(data), size);
  probe::fuzz::expect_only_probe_errors([&] {
    // Why from the second write on: the reader renormalises directions (rounded or hand-written
    // ones are accepted within 2 %), so the first rewrite may change their last digits.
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
