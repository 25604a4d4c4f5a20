// Private to libprobe: the strip height both EXR readers (the C++ API's in exr_io.cpp and the
// core API's in exr_core_reader.cpp) offer, so the two paths stream alike.
#pragma once

namespace probe {

// Rows per strip for a file of this width and compression block height: eight blocks so
// OpenEXR's threads have work, at least 64 rows, but at most ~24 MB of float RGB per strip
// (whole blocks) so a double-buffered pass over a 16k probe stays under 100 MB.
int exr_strip_rows(int lines_per_block, int width);

}  // namespace probe
