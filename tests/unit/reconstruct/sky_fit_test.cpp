// The CIE sky fit (probe/reconstruct/sky_fit.h) against skies rendered with known coefficients (sky_render.h),
// with and without occluders: the reconstruction's required accuracy, "luminance everywhere within
// 2 % of the truth".
#include "probe/reconstruct/sky_fit.h"

#include "probe/core/error.h"
#include "probe/photometry/lights.h"
#include "probe/sky/sky_render.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

const std::array<double, 3> kRec709{0.2126, 0.7152, 0.0722};

struct Rendered {
  Image img;
  Image clean;
  Layout layout{LayoutKind::kLatLong, 1024, 512};
  Vec3 sun;
  double zenith = 0;
};

Rendered render(const SkySpec& sky, double sun_el_deg, double sun_az_deg, const CaptureDefects& d) {
  Rendered r;
  SkyRenderSpec s;
  s.sky = sky;
  s.sun_direction = r.sun = direction_from_deg(sun_az_deg, sun_el_deg);
  s.zenith_luminance_nits = r.zenith = 4000.0;
  s.sun_direct_normal_lux = 90000.0;
  const SkyTruth t = render_sky(r.layout, s, &r.img);
  r.clean = r.img;
  if (d.any()) apply_defects(r.layout, d, t.ground_luminance_nits / s.nits_per_unit, &r.img);
  return r;
}

// Fraction of the samples' solid angle (they are equal-area) the defects changed.
double hidden_fraction(const Rendered& r, const std::vector<SkySample>& all) {
  int hidden = 0;
  for (const auto& s : all) hidden += r.img.at(1, s.x, s.y) != r.clean.at(1, s.x, s.y);
  return static_cast<double>(hidden) / all.size();
}

// Largest |L_fit / L_true − 1| over 4,000 directions of the whole upper hemisphere (sun region
// and horizon included: what the fit did not see is extrapolated).
double max_relative_error(const SkyFitResult& f, const SkySpec& truth, const Vec3& sun, double zenith) {
  const SkyModel fitted(SkySpec::cie_custom(f.coefficients), sun), model(truth, sun);
  const double golden = kPi * (3.0 - std::sqrt(5.0));
  double worst = 0;
  for (int k = 0; k < 4000; ++k) {
    const double y = (k + 0.5) / 4000;
    const double rr = std::sqrt(1.0 - y * y);
    const Vec3 d(rr * std::cos(golden * k), y, rr * std::sin(golden * k));
    const double lt = zenith * model.relative_luminance(d), lf = f.zenith_nits * fitted.relative_luminance(d);
    worst = std::max(worst, std::abs(lf / lt - 1.0));
  }
  return worst;
}

std::vector<SkySample> samples_of(const Rendered& r, double clip = std::numeric_limits<double>::infinity()) {
  SkySampleOptions o;
  o.sun = r.sun;
  o.clip_level = clip;
  o.count = 2000;  // half the tool's default: the tests' skies are exact, and the suite twice as fast
  return sample_sky(r.img, r.layout, kRec709, 179.0, o);
}

// Why 2 %: the reconstruction's required accuracy. Float pixels of an exact render: without
// occluders the fit is limited only by Ceres' tolerances, so the errors measured are ~1e-4.
TEST(SkyFit, RecoversStandardAndCustomSkiesEverywhere) {
  struct Case {
    SkySpec sky;
    double el, az;
  };
  const Case cases[] = {{SkySpec::cie_standard(12), 59.0, 130.0},
                        {SkySpec::cie_standard(12), 20.0, -40.0},
                        {SkySpec::cie_standard(7), 45.0, 10.0},
                        {SkySpec::cie_standard(3), 30.0, 90.0},
                        {SkySpec::cie_custom({0.5, -0.6, 5.0, -2.0, 0.2}), 35.0, 170.0}};
  for (const auto& c : cases) {
    const Rendered r = render(c.sky, c.el, c.az, {});
    const auto s = samples_of(r);
    const SkyFitResult f = fit_cie_sky(s, r.sun, SkyFitOptions{});
    const double err = max_relative_error(f, c.sky, r.sun, r.zenith);
    EXPECT_LT(err, 0.02) << c.sky.name() << " at " << c.el;
    EXPECT_NEAR(f.zenith_nits / r.zenith, 1.0, 0.005) << c.sky.name();
    EXPECT_EQ(f.outlier_fraction, 0.0) << c.sky.name();
    if (c.sky.cie_type) {
      EXPECT_EQ(f.nearest_type, c.sky.cie_type);
    }
  }
}

// About 40 % of the sky hidden by a skyline and foliage (measured 42.5 %): the robust loss and the
// refinement on its inliers keep the fit within 2 % everywhere (measured 1e-5), horizon included.
// (With the loss scale at 0.05 the dim low occluders made cie:11 cheaper than the truth: 37 %.)
TEST(SkyFit, FortyPercentOccludersDoNotSpoilTheFit) {
  CaptureDefects d;
  d.buildings_deg = 15.0;
  d.trees_fraction = 0.45;
  const SkySpec truth = SkySpec::cie_standard(12);
  const Rendered r = render(truth, 59.0, 130.0, d);
  const auto s = samples_of(r);
  const double hidden = hidden_fraction(r, s);
  EXPECT_GT(hidden, 0.35);  // the test's premise: about 40 % hidden
  EXPECT_LT(hidden, 0.45);
  const SkyFitResult f = fit_cie_sky(s, r.sun, SkyFitOptions{});
  EXPECT_LT(max_relative_error(f, truth, r.sun, r.zenith), 0.02);
  EXPECT_NEAR(f.outlier_fraction, hidden, 0.05);  // the occluders, and only they, are outliers
  EXPECT_EQ(f.nearest_type, 12);
}

// Huber is not redescending: its outliers keep a constant pull, so it takes fewer occluders than
// Cauchy (measured: 38 % error at 40 % hidden). A skyline hiding ~20 % it handles.
TEST(SkyFit, HuberLossHandlesASkyline) {
  CaptureDefects d;
  d.buildings_deg = 12.0;
  const SkySpec truth = SkySpec::cie_standard(12);
  const Rendered r = render(truth, 45.0, 30.0, d);
  SkyFitOptions huber;
  huber.loss = RobustLoss::kHuber;
  huber.loss_scale = 0.02;
  EXPECT_LT(max_relative_error(fit_cie_sky(samples_of(r), r.sun, huber), truth, r.sun, r.zenith), 0.02);
}

TEST(SkyFit, StandardTypeIsFoundByTheSameCost) {
  CaptureDefects d;
  d.buildings_deg = 20.0;
  for (int type : {1, 5, 8, 12, 13, 15}) {
    const Rendered r = render(SkySpec::cie_standard(type), 40.0, 60.0, d);
    const SkyFitResult f = fit_standard_type(samples_of(r), r.sun, SkyFitOptions{});
    EXPECT_EQ(f.standard_type, type);
    // Why 0.5 %: the exact distribution and ≥ 60 % inliers; the Cauchy loss's pull from the
    // occluders on the one free scale is of order scale² × outlier share / residual.
    EXPECT_NEAR(f.zenith_nits / r.zenith, 1.0, 0.005) << type;
  }
}

TEST(SkyFit, NearestTypeOfEachStandardTypeIsItself) {
  const Vec3 sun = direction_from_deg(20.0, 35.0);
  for (int t = 1; t <= 15; ++t) {
    double rms = 1;
    // Types 1/3 and 5 differ from 2/4 and 6 only in their indicatrix, which is never 0: distinct.
    EXPECT_EQ(nearest_standard_type(cie_standard_coefficients(t), sun, &rms), t);
    EXPECT_LT(rms, 1e-12);
  }
}

TEST(SkyFit, ASkyNoCieModelDescribesIsReportedAsOutliers) {
  // Independent Gaussian noise of 100 % per channel (clamped at 0): no smooth sky fits within 2 %.
  CaptureDefects d;
  d.noise_sigma = 1.0;
  const Rendered r = render(SkySpec::cie_standard(12), 40.0, 0.0, d);
  const SkyFitResult f = fit_cie_sky(samples_of(r), r.sun, SkyFitOptions{});
  EXPECT_GT(f.outlier_fraction, 0.5);
}

TEST(SkyFit, TooFewSamplesOrBadOptionsAreErrors) {
  const Rendered r = render(SkySpec::cie_standard(12), 40.0, 0.0, {});
  auto s = samples_of(r);
  s.resize(20);
  EXPECT_THROW(fit_cie_sky(s, r.sun, SkyFitOptions{}), DataError);
  EXPECT_THROW(fit_standard_type(s, r.sun, SkyFitOptions{}), DataError);
  SkyFitOptions bad;
  bad.loss_scale = 0.0;
  EXPECT_THROW(fit_cie_sky(samples_of(r), r.sun, bad), UsageError);
  EXPECT_THROW(parse_robust_loss("l2"), UsageError);
  EXPECT_EQ(parse_robust_loss("huber"), RobustLoss::kHuber);
}

}  // namespace
}  // namespace probe
