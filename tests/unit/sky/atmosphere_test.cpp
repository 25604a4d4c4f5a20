#include "probe/sky/atmosphere.h"

#include "probe/core/error.h"

#include <gtest/gtest.h>

#include <cmath>
#include <limits>

namespace {

TEST(StandardPressure, MatchesTheUsStandardAtmosphere1976Table) {
  // U.S. Standard Atmosphere 1976 (NOAA-S/T 76-1562), Table I, pressure at geometric altitude,
  // in Pa. 0.05 hPa: the table's values are rounded to 5 significant figures (1 Pa at 90 kPa).
  const struct { double z_m, p_pa; } table[] = {
      {-1000, 113930}, {0, 101325}, {1000, 89876}, {2000, 79501}, {3000, 70121}, {5000, 54048},
      {8000, 35652},   {11000, 22700}, {15000, 12111}, {20000, 5529.3}};
  for (const auto& row : table)
    EXPECT_NEAR(probe::standard_pressure_hpa(row.z_m), row.p_pa / 100.0, 0.05) << row.z_m << " m";
  // Above 20 km: the 20 km value (documented).
  EXPECT_DOUBLE_EQ(probe::standard_pressure_hpa(50000.0), probe::standard_pressure_hpa(20000.0));
}

TEST(StandardPressure, RejectsNonsense) {
  EXPECT_THROW(probe::standard_pressure_hpa(std::numeric_limits<double>::quiet_NaN()), probe::UsageError);
  EXPECT_THROW(probe::standard_pressure_hpa(-2000.0), probe::UsageError);
  EXPECT_THROW(probe::standard_pressure_hpa(2e5), probe::UsageError);
}

}  // namespace
