// The sun's topocentric position: the NREL Solar Position Algorithm (Reda & Andreas 2004,
// NREL/TP-560-34302 rev. 2008), implemented from the publication; its periodic-term tables are
// data (src/capture/spa_terms.inc). Stated accuracy ±0.0003° for the years −2000…6000.
// Also the inverse problems probe-reconstruct needs: the instants at which the sun has a given
// elevation, and a probe's orientation from the sun's map azimuth.
#pragma once

#include <limits>
#include <vector>

#include "probe/capture/instant.h"

namespace probe {

// Where the observer is and the air the sunlight goes through (for refraction). Checked by every
// function below: latitude [-90, 90], longitude [-180, 180], elevation [-1000, 100000] m,
// pressure (0, 1200] hPa, temperature [-100, 100] °C; NaN or out of range → probe::UsageError.
struct Site {
  double latitude_deg = 0.0;   // north positive, [-90, 90]
  double longitude_deg = 0.0;  // east positive, [-180, 180]
  double elevation_m = 0.0;
  double pressure_hpa = 1013.25;
  double temperature_c = 15.0;
};

// Time scales. delta_t_s = TT − UT1; NaN means "use delta_t_model()" at the instant's decimal
// year, otherwise |ΔT| ≤ 100000 s. dut1_s = UT1 − UTC, |dut1_s| ≤ 1 s (taken as constant over a
// sun_day or times_at_elevation window).
struct TimeScales {
  double delta_t_s = std::numeric_limits<double>::quiet_NaN();
  double dut1_s = 0.0;
};

// ΔT = TT − UT1 in seconds for a decimal year, from the Espenak–Meeus polynomials
// (NASA Five Millennium Canon of Solar Eclipses, 2006), valid −1999…3000; outside, their long-term
// parabola −20 + 32·((y − 1820)/100)². Throws probe::UsageError for a non-finite year.
double delta_t_model(double decimal_year);

struct SolarPosition {
  double zenith_deg = 0.0;        // apparent: topocentric, refraction-corrected (SPA eq. 42)
  double azimuth_deg = 0.0;       // clockwise from true north, [0, 360)
  double true_zenith_deg = 0.0;   // topocentric geometric, no refraction
  double true_azimuth_deg = 0.0;  // equals azimuth_deg (refraction only changes elevation)
  double refraction_deg = 0.0;    // apparent elevation − true elevation
  double declination_deg = 0.0;   // topocentric
  double hour_angle_deg = 0.0;    // topocentric local hour angle H′, (−180, 180], positive west
  double equation_of_time_min = 0.0;  // apparent − mean solar time (SPA A.1), minutes
  double earth_sun_distance_au = 1.0;  // R (SPA eq. 9–12), astronomical units
  // asin(R☉ / distance), R☉ = 695 700 km (IAU 2015 nominal), 1 AU = 149 597 870.7 km
  double angular_radius_deg = 0.0;
  double julian_day_ut1 = 0.0;
  double delta_t_s = 0.0;         // the ΔT actually used
};

// Throws probe::UsageError for out-of-range site or time fields (check_instant, years −2000…6000).
SolarPosition solar_position(const UtcInstant& utc, const Site& site,
                             const TimeScales& scales = {});

// Sunrise, transit and sunset of the UTC day containing `day` (SPA appendix A.2), as UTC
// instants: the events whose times fall in that UTC day (A.2 works in fractions of the UT day),
// so west of Greenwich the sunset found may be the previous local evening's. E.g. the paper's
// example, 2003-10-17 at Golden (UTC−7): sunrise 13:12:43Z, transit 18:46:04Z, sunset 00:20:19Z
// (17:20:19 MST on the 16th). A.2 interpolates α, δ and corrects once: within 2.3 s of the exact
// crossing for |latitude| < 60° (measured), but minutes off, or reporting events that do not
// happen, near the polar circles; an event within a minute or two of 0h UTC may be the adjacent
// day's (A.2 wraps the fractions of day into [0, 1)).
// For the events of any other 24 hours (a local day), or exact times, use times_at_elevation
// with −(0.26667° + atmos_refract) and apparent = false, which is SPA's definition of sunrise.
// rises/sets are false in polar day or night (then sunrise/sunset are unset); which of the two it
// is shows in transit_elevation_deg (apparent topocentric elevation at transit).
struct SunDay {
  UtcInstant transit;
  UtcInstant sunrise;
  UtcInstant sunset;
  bool rises = false;
  bool sets = false;
  double transit_elevation_deg = 0.0;
};
// atmos_refract_deg: the refraction at the horizon (SPA's 0.5667°, in [-5, 5]); sunrise and sunset
// are when the sun's centre has the geometric elevation −(0.26667° + atmos_refract_deg), i.e. the
// upper limb (SPA's 0.26667° radius) touches the refracted horizon.
SunDay sun_day(const UtcInstant& day, const Site& site, const TimeScales& scales = {},
               double atmos_refract_deg = 0.5667);

// An instant at which the sun has the requested elevation.
struct ElevationCrossing {
  UtcInstant utc;
  double azimuth_deg = 0.0;  // compass azimuth at that instant
  bool rising = false;       // morning (elevation increasing) or afternoon
};
// All instants in [from, from + hours) at which the sun's topocentric elevation (apparent if
// `apparent`, else true) equals elevation_deg, sorted in time; solved to better than 0.01 s.
// hours in (0, 8784], elevation_deg in [-90, 90], else probe::UsageError. Apparent elevations in
// the ~0.6° gap where SPA switches refraction off (true elevation −0.8333°) are never reached;
// the apparent sunrise (upper limb on the horizon) is in it: ask for true −0.8333° instead.
std::vector<ElevationCrossing> times_at_elevation(const UtcInstant& from, double hours,
                                                  const Site& site, double elevation_deg,
                                                  bool apparent = true,
                                                  const TimeScales& scales = {});

// A probe's orientation (compass azimuth of the map's centre column, docs/conventions.md) from the
// sun's map azimuth and its true compass azimuth, wrapped to (−180, 180].
double orientation_from_sun(double map_azimuth_deg, double compass_azimuth_deg);

}  // namespace probe
