#include "probe/sky/air_mass.h"

#include "probe/core/error.h"
#include "probe/core/math.h"

#include <gtest/gtest.h>

#include <cmath>

namespace probe {
namespace {

TEST(AirMass, SecantAndKastenForms) {
  // Secant: exact. Kasten–Young at the zenith: 1/(1 + 0.50572 × 96.07995^−1.6364) = 0.99971.
  EXPECT_NEAR(relative_air_mass(30 * kDeg, AirMassModel::kSecant), 2.0, 1e-15);
  EXPECT_NEAR(relative_air_mass(90 * kDeg, AirMassModel::kKastenYoung1989), 0.99971, 1e-5);
  // At the horizon both Kasten forms stay finite: 6.07995^1.6364 / 0.50572 = 37.92 and
  // 3.885^1.253 / 0.15 = 36.51 (to the 2 decimals shown).
  EXPECT_NEAR(relative_air_mass(0.0, AirMassModel::kKastenYoung1989), 37.92, 0.005);
  EXPECT_NEAR(relative_air_mass(0.0, AirMassModel::kKasten1966), 36.51, 0.005);
  EXPECT_TRUE(std::isinf(relative_air_mass(0.0, AirMassModel::kSecant)));
  EXPECT_THROW(relative_air_mass(-0.01, AirMassModel::kSecant), UsageError);
}

}  // namespace
}  // namespace probe
