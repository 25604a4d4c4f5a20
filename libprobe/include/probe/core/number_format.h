// Numbers as messages, reports and file headers print them: one definition for the library and
// the tools (apps/common/tool.h's cli::num, cli::fixed and cli::round6 are these).
#pragma once

#include <string>

namespace probe {

// v with `digits` significant digits (printf %g).
std::string format_sig(double v, int digits = 4);
// v with `decimals` decimals (printf %f), never "-0.000".
std::string format_fixed(double v, int decimals);
// The shortest text that reads back as the same double (std::to_chars).
std::string format_shortest(double v);
// v rounded to 6 significant digits, so that JSON stays readable and golden-testable
// (nlohmann::json's dump() writes the shortest round trip, 15–17 digits for computed values); 0
// and non-finite values unchanged.
double round_sig6(double v);

}  // namespace probe
