#include "probe/sky/sky_model.h"

#include "probe/core/error.h"
#include "probe/core/math.h"
#include "reference_tsv.h"

#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <string>
#include <vector>

namespace probe {
namespace {

// The reference tables give azimuths clockwise from north; with orientation 0 (docs/conventions.md)
// that is the map azimuth.
Vec3 from_alt_az_deg(double alt, double az) { return sky_direction(alt * kDeg, az * kDeg); }

// E_h/L_z by the reference's own method (docs/formulas.md §9): a lat-long sum with exact
// cosine-weighted band weights over the upper half of a 2H × H map.
double latlong_horizontal(const SkyModel& m, int h) {
  const int w = 2 * h;
  double sum = 0;
  for (int j = 0; j < h / 2; ++j) {
    const double top = kPi * j / h, bot = kPi * (j + 1) / h, mid = kPi * (j + 0.5) / h;
    const double weight = (2 * kPi / w) * (std::sin(bot) * std::sin(bot) - std::sin(top) * std::sin(top)) / 2;
    double row = 0;
    for (int i = 0; i < w; ++i) {
      const double phi = 2 * kPi * (i + 0.5) / w;
      row += m.relative_luminance(
          Vec3(std::sin(mid) * std::sin(phi), std::cos(mid), -std::sin(mid) * std::cos(phi)));
    }
    sum += row * weight;
  }
  return sum;
}

std::string model_column(int type) { return "cie" + std::to_string(type); }

TEST(SkyModel, CieEhOverLzMatchesReferenceForAll15TypesAndAltitudes) {
  const testing::ReferenceTable t = testing::read_reference("cie_Eh_over_Lz.tsv");
  ASSERT_EQ(t.rows.size(), 15u);
  const double alts[] = {5, 10, 15, 20, 30, 40, 45, 50, 60, 70, 80, 90};
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const int type = std::stoi(t.text(r, "type"));
    for (double alt : alts) {
      const std::string col = "alt" + std::to_string(static_cast<int>(alt));
      const double want = t.number(r, col);
      const SkyModel m(SkySpec::cie_standard(type), from_alt_az_deg(alt, 123.0));
      const double got = m.horizontal_factor_sr();
      // The required accuracy of the CIE skies' E_h/L_z.
      EXPECT_NEAR(got / want, 1.0, 1e-4) << "type " << type << " alt " << alt;
      // Tighter: the table is its 4096 × 2048 grid sum rounded to 5 decimals (±5e-6). That sum
      // differs from the exact integral by up to 9.5e-7 relative (type 15 at 5°, measured;
      // data/README.md's "3e-7" holds for the types 1, 5, 12 it checked), hence 1e-6.
      EXPECT_NEAR(got, want, 5e-6 + 1e-6 * want) << "type " << type << " alt " << alt;
    }
  }
}

TEST(SkyModel, IntegralAgreesWithExtrapolatedLatLongSums) {
  // An independent check of the quadrature's 1e-7 claim: the exact-band lat-long sum converges
  // as h² (docs/formulas.md §9.3), so Richardson's (4 S(2h) − S(h))/3 from 512 and 1024 rows
  // removes the leading term; what is left was measured at ≤ 5e-9, hence 2e-8.
  const struct {
    SkySpec spec;
    double alt;
  } cases[] = {{SkySpec::cie_standard(12), 10.0},
               {SkySpec::cie_standard(15), 30.0},
               {SkySpec::simple(SkyKind::kRadianceIntermediate), 45.0},
               {SkySpec::perez(3.0, 0.15), 25.0}};
  for (const auto& c : cases) {
    const SkyModel m(c.spec, from_alt_az_deg(c.alt, 40.0));
    const double s1 = latlong_horizontal(m, 512), s2 = latlong_horizontal(m, 1024);
    EXPECT_NEAR(m.horizontal_factor_sr() / ((4 * s2 - s1) / 3), 1.0, 2e-8) << c.spec.name();
  }
}

TEST(SkyModel, UniformAndOvercastIntegralsAreExact) {
  // Closed forms; 1e-12 is quadrature rounding, far below the adaptive tolerance's effect.
  for (double alt : {0.0, 17.0, 90.0}) {
    const SkyModel uniform(SkySpec::cie_standard(5), from_alt_az_deg(alt, 10));
    EXPECT_NEAR(uniform.horizontal_factor_sr(), kPi, 1e-12);
    EXPECT_NEAR(uniform.luminance_integral_sr(), 2 * kPi, 1e-12);
    const SkyModel overcast(SkySpec::simple(SkyKind::kCieOvercast), from_alt_az_deg(alt, 10));
    EXPECT_NEAR(overcast.horizontal_factor_sr(), 7 * kPi / 9, 1e-12);  // docs/formulas.md §2
    EXPECT_NEAR(overcast.luminance_integral_sr(), 4 * kPi / 3, 1e-12);  // 2π(1 + 1)/3
  }
}

TEST(SkyModel, ZenithSunIndicatrixSkiesMatchClosedForm) {
  // Types 6–8 have no gradation (a = 0); with the sun at the zenith γ = Z, and
  // ∫₀^{π/2} e^{dZ} sin Z cos Z dZ = (e^{dπ/2} + 1)/(d² + 4), so E_h/L_z is in closed form.
  for (int type : {6, 7, 8}) {
    const SkyCoefficients k = cie_standard_coefficients(type);
    const double edp = std::exp(k.d * kPi / 2);
    const double f0 = 1 - k.c * edp;
    const double want = 2 * kPi * (f0 / 2 + k.c * (edp + 1) / (k.d * k.d + 4) + k.e / 4) /
                        (f0 + k.c + k.e);
    const SkyModel m(SkySpec::cie_standard(type), Vec3(0, 1, 0));
    EXPECT_NEAR(m.horizontal_factor_sr() / want, 1.0, 1e-12) << type;  // rounding only
  }
}

TEST(SkyModel, RelativeLuminanceMatchesReferenceValues) {
  const testing::ReferenceTable t = testing::read_reference("sky_reference_values.tsv");
  ASSERT_EQ(t.rows.size(), 44u);
  struct Column {
    std::string name;
    SkySpec spec;
  };
  std::vector<Column> columns;
  for (int type = 1; type <= 15; ++type) columns.push_back({model_column(type), SkySpec::cie_standard(type)});
  columns.push_back({"cie1973_clear", SkySpec::simple(SkyKind::kCie1973Clear)});
  columns.push_back({"ies_partly_cloudy", SkySpec::simple(SkyKind::kIesPartlyCloudy)});
  columns.push_back({"cie_overcast", SkySpec::simple(SkyKind::kCieOvercast)});
  columns.push_back({"radiance_intermediate", SkySpec::simple(SkyKind::kRadianceIntermediate)});
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const Vec3 sun = from_alt_az_deg(t.number(r, "sun_alt"), t.number(r, "sun_az"));
    const Vec3 view = from_alt_az_deg(t.number(r, "view_alt"), t.number(r, "view_az"));
    // Our frame must give the table's γ (printed to 1e-6°).
    EXPECT_NEAR(std::acos(std::clamp(sun.dot(view), -1.0, 1.0)) / kDeg, t.number(r, "gamma_deg"), 2e-6);
    for (const Column& c : columns) {
      const SkyModel m(c.spec, sun);
      // The required accuracy is 1e-6; we hold 1e-7: the table has 9 significant digits,
      // and its random directions are printed to 1e-6° (≤ 3e-8 relative on the steepest
      // indicatrix). Measured worst: 1.9e-8.
      EXPECT_NEAR(m.relative_luminance(view) / t.number(r, c.name), 1.0, 1e-7)
          << c.name << " row " << r;
    }
  }
}

TEST(SkyModel, EveryModelIsOneAtTheZenithAndZeroBelowTheHorizon) {
  const SkySpec specs[] = {SkySpec::cie_standard(1), SkySpec::cie_standard(15),
                           SkySpec::cie_custom({4, -0.7, 0, -1, 0}),
                           SkySpec::simple(SkyKind::kCie1973Clear),
                           SkySpec::simple(SkyKind::kIesPartlyCloudy),
                           SkySpec::simple(SkyKind::kCieOvercast),
                           SkySpec::simple(SkyKind::kRadianceIntermediate), SkySpec::perez(1.0, 0.3),
                           SkySpec::perez(8.0, 0.1)};
  for (const SkySpec& s : specs) {
    for (double alt : {0.0, 33.0, 90.0}) {
      const SkyModel m(s, from_alt_az_deg(alt, 250));
      EXPECT_NEAR(m.relative_luminance(Vec3(0, 1, 0)), 1.0, 1e-15) << s.name();  // by construction
      EXPECT_EQ(m.relative_luminance(from_alt_az_deg(-0.01, 250)), 0.0) << s.name();
      EXPECT_EQ(m.relative_luminance(Vec3(0, -1, 0)), 0.0) << s.name();
      EXPECT_TRUE(std::isfinite(m.relative_luminance(Vec3(1, 0, 0)))) << s.name();
    }
  }
}

TEST(SkyModel, Type12ReproducesCie1973ClearSky) {
  // docs/formulas.md §1.3: 0.91 ≈ 1 − 10 e^{−3π/2} = 0.910167. The bound on the ratio (not the
  // 1 ± 1.1e-4 sometimes quoted): with δ = 1.67e-4 the ratio is
  // (1 + δ/f(γ)) / (1 + δ/f(Z_s)), f the 1973 indicatrix (0.977 … 11.36), so |ratio − 1| ≤
  // δ (1/0.977 − 1/11.36) = 1.57e-4 (reached for a high sun and γ ≈ 100°).
  for (double alt : {5.0, 40.0, 80.0}) {
    const SkyModel t12(SkySpec::cie_standard(12), from_alt_az_deg(alt, 0));
    const SkyModel c73(SkySpec::simple(SkyKind::kCie1973Clear), from_alt_az_deg(alt, 0));
    for (double va = 0; va <= 90; va += 15) {
      for (double vz = 0; vz < 360; vz += 30) {
        const Vec3 v = from_alt_az_deg(va, vz);
        EXPECT_NEAR(t12.relative_luminance(v) / c73.relative_luminance(v), 1.0, 1.6e-4);
      }
    }
  }
}

TEST(SkyModel, DependsOnlyOnAzimuthRelativeToTheSunAndIsMirrorSymmetric) {
  const SkyModel a(SkySpec::cie_standard(13), from_alt_az_deg(30, 0));
  const SkyModel b(SkySpec::cie_standard(13), from_alt_az_deg(30, 77));
  for (double d : {10.0, 95.0, 170.0}) {
    const double la = a.relative_luminance(from_alt_az_deg(20, d));
    EXPECT_NEAR(b.relative_luminance(from_alt_az_deg(20, 77 + d)) / la, 1.0, 1e-13);  // rounding
    EXPECT_NEAR(a.relative_luminance(from_alt_az_deg(20, -d)) / la, 1.0, 1e-13);
  }
}

TEST(SkyModel, ScalingHelpersInvertEachOther) {
  const SkyModel m(SkySpec::cie_standard(12), from_alt_az_deg(35, 0));
  const double f = m.horizontal_factor_sr();
  EXPECT_DOUBLE_EQ(m.horizontal_for_zenith(5000.0), 5000.0 * f);
  EXPECT_NEAR(m.zenith_for_horizontal(m.horizontal_for_zenith(5000.0)), 5000.0, 1e-9);
}

TEST(SkyModel, RejectsASunBelowTheHorizonAndImpossibleSkies) {
  EXPECT_THROW(SkyModel(SkySpec::cie_standard(12), from_alt_az_deg(-1, 0)), UsageError);
  EXPECT_THROW(SkyModel(SkySpec::cie_standard(12), Vec3(0, 0, 0)), UsageError);
  EXPECT_THROW(cie_standard_coefficients(16), UsageError);
  // f(Z_s) φ(0) ≤ 0: no positive zenith luminance to normalise by.
  EXPECT_THROW(SkyModel(SkySpec::cie_custom({-2, -0.1, 0, -1, 0}), Vec3(0, 1, 0)), UsageError);
}

// --- L_max / L_min (data/ratio_maxmin.tsv) ---

// Relative luminance at (altitude, azimuth difference from the sun), degrees; NaN inside the
// solar disk (γ < 0.2665°, gendaylit's half angle), which the table excludes.
double sky_at(const SkyModel& m, double alt, double daz) {
  const Vec3 v = from_alt_az_deg(std::clamp(alt, 0.0, 90.0), daz);
  if (std::acos(std::clamp(v.dot(m.sun_direction()), -1.0, 1.0)) < 0.2665 * kDeg) return NAN;
  return m.relative_luminance(v);
}

// The point of the disk rim (γ just above 0.2665°) at angle ψ from the upward vertical.
Vec3 rim_point(const Vec3& sun, double psi) {
  const double r = 0.2665 * kDeg * (1 + 1e-9);
  Vec3 up = Vec3(0, 1, 0) - sun * sun.y;
  up = up.length() > 1e-9 ? up.normalized() : Vec3(0, 0, -1);
  const Vec3 side = sun.cross(up).normalized();
  return sun * std::cos(r) + (up * std::cos(psi) + side * std::sin(psi)) * std::sin(r);
}

// Extreme (sign +1 max, −1 min) of L over the domain: a 0.5° grid refined by pattern search,
// and the disk rim sampled every 0.1° and refined by bisection of the step.
double extreme(const SkyModel& m, double sign) {
  double best = -INFINITY, ba = 0, bd = 0;
  auto consider = [&](double alt, double daz) {
    const double v = sign * sky_at(m, alt, daz);
    if (v > best) best = v, ba = alt, bd = daz;
  };
  for (double alt = 0; alt <= 90; alt += 0.5) {
    for (double daz = 0; daz <= 180; daz += 0.5) consider(alt, daz);
  }
  for (double step = 0.25; step > 1e-7; step /= 2) {
    for (bool moved = true; moved;) {
      const double a0 = ba, d0 = bd, before = best;
      for (double da : {-step, 0.0, step}) {
        for (double dd : {-step, 0.0, step}) {
          consider(std::clamp(a0 + da, 0.0, 90.0), std::clamp(d0 + dd, 0.0, 180.0));
        }
      }
      moved = best > before;
    }
  }
  const Vec3 s = m.sun_direction();
  auto rim = [&](double psi) {
    const Vec3 v = rim_point(s, psi);
    return v.y < 0 ? -INFINITY : sign * m.relative_luminance(v);
  };
  double bp = 0, rim_best = -INFINITY;
  for (double psi = 0; psi <= kPi; psi += 0.1 * kDeg) {
    if (rim(psi) > rim_best) rim_best = rim(psi), bp = psi;
  }
  for (double step = 0.05 * kDeg; step > 1e-12; step /= 2) {
    for (double p : {bp - step, bp + step}) {
      if (rim(p) > rim_best) rim_best = rim(p), bp = p;
    }
  }
  return sign * std::max(best, rim_best);
}

TEST(SkyModel, MaxMinRatiosMatchReferenceTable) {
  const testing::ReferenceTable t = testing::read_reference("ratio_maxmin.tsv", true);
  ASSERT_GT(t.rows.size(), 90u);
  for (std::size_t r = 0; r < t.rows.size(); ++r) {
    const std::string model = t.text(r, "model");
    const SkySpec spec = model == "CIE1973_clear"       ? SkySpec::simple(SkyKind::kCie1973Clear)
                         : model == "CIE_type12"        ? SkySpec::cie_standard(12)
                         : model == "CIE_type13"        ? SkySpec::cie_standard(13)
                         : model == "IES_partly_cloudy" ? SkySpec::simple(SkyKind::kIesPartlyCloudy)
                                                        : SkySpec::simple(SkyKind::kRadianceIntermediate);
    const SkyModel m(spec, from_alt_az_deg(t.number(r, "sun_alt_deg"), 0));
    // The table is the better of a 0.05° grid and Nelder–Mead, printed to 5 decimals (half a
    // digit allowed). Its search stops short of the true extreme by up to 9e-5 relative (the
    // intermediate sky's maximum at 35°: 3.99934 here against its 3.99898), hence 1e-4.
    const std::string max_cell = t.text(r, "Lmax/Lz"), min_cell = t.text(r, "Lmin/Lz");
    const double want_max = t.number(r, "Lmax/Lz"), want_min = t.number(r, "Lmin/Lz");
    EXPECT_NEAR(extreme(m, 1), want_max, 1e-4 * want_max + testing::half_last_digit(max_cell))
        << model << " at " << t.text(r, "sun_alt_deg");
    EXPECT_NEAR(extreme(m, -1), want_min, 1e-4 * want_min + testing::half_last_digit(min_cell))
        << model << " at " << t.text(r, "sun_alt_deg");
  }
}

}  // namespace
}  // namespace probe
