#include "probe/sky/perez_sky.h"

#include "probe/sky/daylight.h"
#include "probe/core/error.h"
#include "probe/core/math.h"
#include "reference_tsv.h"

#include <gtest/gtest.h>

#include <cmath>
#include <optional>
#include <string>

namespace probe {
namespace {

std::size_t param_index(const std::string& p) { return static_cast<std::size_t>(p[0] - 'a'); }

TEST(SkyPerez, EmbeddedCoefficientsAreTheReferenceTable) {
  const testing::ReferenceTable t = testing::read_reference("perez_allweather_coeffs.tsv");
  ASSERT_EQ(t.rows.size(), 40u);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const int bin = std::stoi(t.text(r, "bin"));
    const auto& row = perez_bin_table(bin)[param_index(t.text(r, "param"))];
    for (std::size_t j = 0; j < 4; ++j) {
      // Both are the same 4-decimal transcription of gendaylit.c: equal to rounding of strtod.
      EXPECT_NEAR(row[j], t.number(r, "x" + std::to_string(j + 1)), 1e-12) << "bin " << bin;
    }
    // The bin edges: lower edge inclusive.
    EXPECT_EQ(perez_bin(t.number(r, "eps_lo")), bin);
    EXPECT_EQ(perez_bin(std::nextafter(t.number(r, "eps_hi"), 0.0)), bin);
  }
  EXPECT_EQ(perez_bin(0.5), 1);
  EXPECT_EQ(perez_bin(50.0), 8);
}

TEST(SkyPerez, EmbeddedEfficacyCoefficientsAreTheReferenceTable) {
  const testing::ReferenceTable t = testing::read_reference("perez_luminous_efficacy.tsv");
  int checked = 0;
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string model = t.text(r, "model");
    if (model == "global") continue;  // not used: we never split global irradiance
    const int bin = std::stoi(t.text(r, "bin"));
    const auto& row = model == "diffuse" ? perez_diffuse_efficacy_row(bin) : perez_direct_efficacy_row(bin);
    const char* names[] = {"a", "b", "c", "d"};
    for (std::size_t j = 0; j < 4; ++j) EXPECT_NEAR(row[j], t.number(r, names[j]), 1e-12) << model << bin;
    ++checked;
  }
  EXPECT_EQ(checked, 16);
}

TEST(SkyPerez, CoefficientsFollowTheFormulaAndBinOneExceptions) {
  // Recomputed here from the TSV (not the embedded table) with the formulas of docs/formulas.md §5.
  const testing::ReferenceTable t = testing::read_reference("perez_allweather_coeffs.tsv");
  auto x = [&](int bin, char param, int j) {
    for (std::size_t r = 0; r < t.rows.size(); ++r) {
      if (std::stoi(t.text(r, "bin")) == bin && t.text(r, "param")[0] == param) {
        return t.number(r, "x" + std::to_string(j));
      }
    }
    ADD_FAILURE() << "no row";
    return 0.0;
  };
  const double z = 0.6, dl = 0.3;
  const SkyCoefficients k6 = perez_coefficients(3.0, dl, z);  // bin 6, no clamp
  EXPECT_NEAR(k6.a, x(6, 'a', 1) + x(6, 'a', 2) * z + dl * (x(6, 'a', 3) + x(6, 'a', 4) * z), 1e-14);
  EXPECT_NEAR(k6.e, x(6, 'e', 1) + x(6, 'e', 2) * z + dl * (x(6, 'e', 3) + x(6, 'e', 4) * z), 1e-14);
  const SkyCoefficients k1 = perez_coefficients(1.01, dl, z);  // bin 1
  EXPECT_NEAR(k1.c, std::exp(std::pow(dl * (x(1, 'c', 1) + x(1, 'c', 2) * z), x(1, 'c', 3))) - x(1, 'c', 4), 1e-14);
  EXPECT_NEAR(k1.d, -std::exp(dl * (x(1, 'd', 1) + x(1, 'd', 2) * z)) + x(1, 'd', 3) + dl * x(1, 'd', 4), 1e-14);
  EXPECT_NEAR(k1.b, x(1, 'b', 1) + x(1, 'b', 2) * z + dl * (x(1, 'b', 3) + x(1, 'b', 4) * z), 1e-14);
}

TEST(SkyPerez, GendaylitClampsApply) {
  auto same = [](const SkyCoefficients& p, const SkyCoefficients& q) {
    return p.a == q.a && p.b == q.b && p.c == q.c && p.d == q.d && p.e == q.e;
  };
  // Δ ≥ 0.2 in bins 2–5 (1.065 < ε < 2.8) only.
  EXPECT_TRUE(same(perez_coefficients(1.5, 0.05, 0.5), perez_coefficients(1.5, 0.2, 0.5)));
  EXPECT_FALSE(same(perez_coefficients(3.0, 0.05, 0.5), perez_coefficients(3.0, 0.2, 0.5)));
  // 0.01 ≤ Δ ≤ 0.6 everywhere.
  EXPECT_TRUE(same(perez_coefficients(5.0, 0.9, 0.5), perez_coefficients(5.0, 0.6, 0.5)));
  EXPECT_TRUE(same(perez_coefficients(5.0, 0.0, 0.5), perez_coefficients(5.0, 0.01, 0.5)));
  // ε below 1 is bin 1; above 12 is bin 8.
  EXPECT_TRUE(same(perez_coefficients(0.9, 0.3, 0.5), perez_coefficients(1.0, 0.3, 0.5)));
  EXPECT_TRUE(same(perez_coefficients(20.0, 0.3, 0.5), perez_coefficients(7.0, 0.3, 0.5)));
  EXPECT_THROW(perez_coefficients(2.0, 0.2, -0.1), UsageError);
}

TEST(SkyPerez, ModelIsRelativeSymmetricAndNonNegative) {
  for (double eps : {1.0, 1.1, 1.3, 1.7, 2.3, 3.5, 5.0, 8.0}) {
    for (double delta : {0.01, 0.15, 0.45}) {
      for (double alt : {2.0, 30.0, 75.0}) {
        // Bin 6 at Δ = 0.01 is outside the fit's range: negative everywhere for a high sun (made
        // uniform, as gendaymtx does), negative at the zenith only for a lower one (refused).
        const bool fringe = eps == 3.5 && delta == 0.01;
        std::optional<SkyModel> made;
        try {
          made.emplace(SkySpec::perez(eps, delta), sky_direction(alt * kDeg, 0.4));
        } catch (const UsageError&) {
          EXPECT_TRUE(fringe) << eps << " " << delta << " " << alt;
          continue;
        }
        const SkyModel& m = *made;
        EXPECT_TRUE(!m.made_uniform() || fringe) << eps << " " << delta << " " << alt;
        EXPECT_NEAR(m.relative_luminance(Vec3(0, 1, 0)), 1.0, 1e-15);  // L/L_z by construction
        for (double va = 0; va <= 90; va += 10) {
          for (double da = 5; da < 180; da += 35) {
            const double l = m.relative_luminance(sky_direction(va * kDeg, 0.4 + da * kDeg));
            EXPECT_GE(l, 0.0);
            EXPECT_TRUE(std::isfinite(l));
            // Mirror symmetry about the solar meridian (rounding only).
            EXPECT_NEAR(m.relative_luminance(sky_direction(va * kDeg, 0.4 - da * kDeg)), l, 1e-12 * (1 + l));
          }
        }
        const double f = m.horizontal_factor_sr();
        EXPECT_TRUE(f > 0 && std::isfinite(f)) << eps << " " << delta << " " << alt;
      }
    }
  }
}

TEST(SkyPerez, PartlyNegativeZenithIsRefused) {
  // Bin 4 at Δ = 0.6 with the sun at the zenith: c < 0 makes the circumsolar sky (and so the
  // zenith) negative while the rest is positive; there is no L/L_z to normalise by.
  EXPECT_THROW(SkyModel(SkySpec::perez(1.7, 0.6), Vec3(0, 1, 0)), UsageError);
  // Bin 6, Δ = 0.01, sun at 40°: b < 0, so the horizon is bright while the zenith is negative.
  EXPECT_THROW(SkyModel(SkySpec::perez(3.5, 0.01), sky_direction(40 * kDeg, 0)), UsageError);
  // The same at 75°: b > 0 and a < −e^{−b}, so 1 + a e^{b/cos Z} < 0 over the whole sky.
  const SkyModel uniform(SkySpec::perez(3.5, 0.01), sky_direction(75 * kDeg, 0));
  EXPECT_TRUE(uniform.made_uniform());
  EXPECT_NEAR(uniform.horizontal_factor_sr(), kPi, 1e-12);  // the uniform sky's closed form
}

TEST(SkyPerez, ConditionFromIrradianceInvertsPerezEquations) {
  // Perez et al. 1990 eqs. 1–2 inverted as gendaymtx.c CalcDiffuseIrradiance and
  // CalcDirectIrradiance: E_d = Δ E₀ / m, E_dn = E_d (ε − 1)(1 + 1.041 Z³).
  const int day = 80;
  const double z = 50 * kDeg, eps = 3.2, delta = 0.25;
  const double m = relative_air_mass(kPi / 2 - z, AirMassModel::kKasten1966);
  const double diffuse = delta * 1367.0 * perez_eccentricity(day) / m;
  const double direct = diffuse * (eps - 1) * (1 + 1.041 * z * z * z);
  const PerezCondition k = perez_condition_from_irradiance(diffuse, direct, z, day);
  EXPECT_NEAR(k.epsilon, eps, 1e-12);
  EXPECT_NEAR(k.delta, delta, 1e-12);
  // Clamps: an overcast reading with no direct beam is ε = 1; a huge diffuse is Δ = 0.6.
  EXPECT_EQ(perez_condition_from_irradiance(100.0, 0.0, z, day).epsilon, 1.0);
  EXPECT_EQ(perez_condition_from_irradiance(2000.0, 0.0, z, day).delta, 0.6);
  EXPECT_THROW(perez_condition_from_irradiance(0.0, 100.0, z, day), UsageError);
  // Spencer eccentricity: 1.000110 + 0.034221 + 0.000719 on 1 January (sum of the cosines).
  EXPECT_NEAR(perez_eccentricity(1), 1.035050, 1e-12);
}

TEST(SkyPerez, ConditionFromIlluminanceFindsTheFixedPoint) {
  // Make illuminances from a known condition with the efficacy models, then recover it.
  const int day = 200;
  const double z = 35 * kDeg, water = 2.0;
  for (const PerezCondition want : {PerezCondition{4.0, 0.18}, PerezCondition{1.8, 0.3},
                                    PerezCondition{1.03, 0.35}, PerezCondition{7.0, 0.12}}) {
    const double m = relative_air_mass(kPi / 2 - z, AirMassModel::kKasten1966);
    const double diffuse = want.delta * 1367.0 * perez_eccentricity(day) / m;
    const double direct = diffuse * (want.epsilon - 1) * (1 + 1.041 * z * z * z);
    const double diffuse_lux = diffuse * perez_diffuse_efficacy(want, z, water);
    const double direct_lux = direct * perez_direct_efficacy(want, z, water);
    const PerezCondition got = perez_condition_from_illuminance(diffuse_lux, direct_lux, z, day, water);
    // Converged to 1e-9 in irradiance; ε and Δ are linear in it, so 1e-7 is generous.
    EXPECT_NEAR(got.epsilon, want.epsilon, 1e-7 * want.epsilon);
    EXPECT_NEAR(got.delta, want.delta, 1e-7);
  }
}

TEST(SkyPerez, SpecNamesAndModelCoefficients) {
  const SkySpec s = parse_sky_spec("perez:3.5,0.1");
  const SkyModel m(s, sky_direction(40 * kDeg, 0));
  const SkyCoefficients k = perez_coefficients(3.5, 0.1, 50 * kDeg);
  EXPECT_NEAR(m.coefficients().a, k.a, 1e-12);  // the model's sun zenith is 50° to rounding
  EXPECT_NEAR(m.coefficients().d, k.d, 1e-12);
}

}  // namespace
}  // namespace probe
