// What a sky model is asked for, without its sun: the kind (CIE S 011 general skies, CIE 1973
// clear, IES partly cloudy, CIE overcast, Radiance intermediate, Perez all-weather), its
// coefficients, and the names the tools read and print.
#pragma once

#include <string>
#include <string_view>

namespace probe {

enum class SkyKind {
  kCieGeneral,            // CIE S 011/E:2003 general sky, standard type 1–15 or custom a…e
  kCie1973Clear,          // Kittler's clear sky, the "0.91" form (gensky +s)
  kIesPartlyCloudy,       // IES RP-21 partly cloudy sky
  kCieOvercast,           // Moon–Spencer (1 + 2 cos Z)/3, the traditional CIE overcast sky
  kRadianceIntermediate,  // Radiance skybright.cal intersky (gensky +i)
  kPerez,                 // Perez, Seals & Michalsky 1993 all-weather sky
};

// The five coefficients of a gradation × indicatrix sky (dimensionless; d per radian).
// CIE S 011: φ(Z) = 1 + a exp(b / cos Z), f(γ) = 1 + c [exp(dγ) − exp(dπ/2)] + e cos²γ.
// Perez 1993 uses the same letters for 1 + a exp(b / cos Z) and 1 + c exp(dγ) + e cos²γ.
struct SkyCoefficients {
  double a = 0, b = 0, c = 0, d = 0, e = 0;
};

// The 15 standard types of CIE S 011/E:2003 Table 1 (docs/formulas.md). Throws
// UsageError unless 1 ≤ type ≤ 15.
SkyCoefficients cie_standard_coefficients(int type);

// A named sky without its sun: what the user asked for.
struct SkySpec {
  SkyKind kind = SkyKind::kCieGeneral;
  int cie_type = 12;            // kCieGeneral: 1…15, or 0 for custom coefficients
  SkyCoefficients cie = cie_standard_coefficients(12);  // kCieGeneral
  double perez_epsilon = 1.0;   // kPerez: sky clearness ε (≥ 1)
  double perez_delta = 0.2;     // kPerez: sky brightness Δ

  static SkySpec cie_standard(int type);
  // Throws UsageError when b > 0 (the gradation diverges at the horizon).
  static SkySpec cie_custom(const SkyCoefficients& coefficients);
  static SkySpec simple(SkyKind kind);  // the parameterless kinds
  // ε and Δ as given; the model applies gendaylit's clamps (perez_sky.h).
  static SkySpec perez(double epsilon, double delta);

  // The canonical name, which parse_sky_spec reads back: "cie:12", "cie-custom:4,-0.7,0,-1,0",
  // "cie-clear", "ies-partly-cloudy", "cie-overcast", "radiance-intermediate", "perez:2.5,0.2".
  std::string name() const;
};

// Reads a name as written by SkySpec::name(). Throws UsageError listing the accepted names.
SkySpec parse_sky_spec(std::string_view text);
// The accepted names, for --help and error messages.
std::string sky_spec_names();

}  // namespace probe
