#include "probe/codec.h"

namespace probe {

Image read_all(RowSource& src) {
  Image img = Image::uninitialized(src.width(), src.height());
  img.meta = src.meta();
  const std::size_t w = static_cast<std::size_t>(src.width());
  while (src.next_row() < src.height()) {
    const int y = src.next_row();
    int n = src.preferred_strip();
    if (n < 1) n = 1;
    if (y + n > src.height()) n = src.height() - y;
    src.read_rows(n, img.plane(0) + y * w, img.plane(1) + y * w, img.plane(2) + y * w);
  }
  return img;
}

}  // namespace probe
