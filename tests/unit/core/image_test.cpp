#include "probe/core/image.h"

#include <gtest/gtest.h>

namespace probe {
namespace {

TEST(Image, PlanesAreSeparateAndRowMajor) {
  Image img(4, 2);
  img.at(0, 3, 1) = 1.0f;
  img.at(2, 0, 0) = 2.0f;
  EXPECT_EQ(img.plane(0)[1 * 4 + 3], 1.0f);
  EXPECT_EQ(img.plane(2)[0], 2.0f);
  EXPECT_EQ(img.plane(1)[7], 0.0f);
  EXPECT_EQ(img.pixel_count(), 8u);
}

}  // namespace
}  // namespace probe
