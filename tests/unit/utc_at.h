// A UTC instant from its fields, for tests.
#pragma once

#include "probe/capture/instant.h"

namespace probe::testing {

inline UtcInstant at(int y, int mo, int d, int h = 0, int mi = 0, double s = 0.0) {
  UtcInstant t;
  t.year = y;
  t.month = mo;
  t.day = d;
  t.hour = h;
  t.minute = mi;
  t.second = s;
  return t;
}

}  // namespace probe::testing
