// RGBE pixels and scanlines: conversion to float (SSE2 where the target has it), Radiance's
// setcolr encoding, and the new- and old-style run-length scanline codes (rgbe_internal.h).
// Format: Radiance src/common/color.c (colr_color, setcolr, freadcolrs, fwritecolrs).
#include "io/rgbe_internal.h"

#include <array>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace probe::rgbe_detail {
namespace {

// Why: Radiance's own colr_color decodes (m + ½)·2^(e−136), and e = 0 as exactly 0. Its
// encoder setcolr truncates each mantissa, so +½ puts the value at the centre of its
// quantisation step (unbiased); OIIO's m·2^(e−136) reads 0.2–0.4 % low on the largest channel
// (OpenImageIO 2.4's HDR reader). The 2^(e−136) table avoids ldexp per pixel; products are exact
// in float (9 significant bits times a power of two, subnormals included).
std::array<float, 256> make_exponent_table() {
  std::array<float, 256> t{};
  t[0] = 0.0f;
  for (int e = 1; e < 256; ++e) t[e] = static_cast<float>(std::ldexp(1.0, e - 136));
  return t;
}
const std::array<float, 256> kExponentScale = make_exponent_table();

// Pixels [x0, x1) of one scanline held as four planes: R, G, B, E.
void planes_to_float_scalar(const std::uint8_t* pr, const std::uint8_t* pg,
                            const std::uint8_t* pb, const std::uint8_t* pe, int x0, int x1,
                            float* r, float* g, float* b) {
  for (int x = x0; x < x1; ++x) {
    const float s = kExponentScale[pe[x]];
    r[x] = (static_cast<float>(pr[x]) + 0.5f) * s;
    g[x] = (static_cast<float>(pg[x]) + 0.5f) * s;
    b[x] = (static_cast<float>(pb[x]) + 0.5f) * s;
  }
}

#if defined(__SSE2__)
// Zero-extends 16 bytes into four vectors of four 32-bit lanes.
void widen(__m128i v, __m128i out[4]) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i lo = _mm_unpacklo_epi8(v, zero);
  const __m128i hi = _mm_unpackhi_epi8(v, zero);
  out[0] = _mm_unpacklo_epi16(lo, zero);
  out[1] = _mm_unpackhi_epi16(lo, zero);
  out[2] = _mm_unpacklo_epi16(hi, zero);
  out[3] = _mm_unpackhi_epi16(hi, zero);
}

void convert_channel_block(const std::uint8_t* src, const __m128 scale[4], float* dst) {
  __m128i m[4];
  widen(_mm_loadu_si128(reinterpret_cast<const __m128i*>(src)), m);
  const __m128 half = _mm_set1_ps(0.5f);
  for (int k = 0; k < 4; ++k)
    _mm_storeu_ps(dst + 4 * k, _mm_mul_ps(_mm_add_ps(_mm_cvtepi32_ps(m[k]), half), scale[k]));
}

// Converts whole blocks of 16 pixels; returns how many pixels it did.
// Why: SSE2 (every x86-64) converts 16 pixels in about the time the scalar loop takes for 4.
// The scale 2^(e−136) is built in the float's exponent bits, (e − 9) << 23, which holds for
// e ≥ 10; e = 0 is masked to 0, and blocks holding e = 1…9 (subnormal scales, in practice
// never) go through the table.
int planes_to_float_sse2(const std::uint8_t* pr, const std::uint8_t* pg, const std::uint8_t* pb,
                         const std::uint8_t* pe, int width, float* r, float* g, float* b) {
  const __m128i zero = _mm_setzero_si128();
  const __m128i one8 = _mm_set1_epi8(1);
  const __m128i eight8 = _mm_set1_epi8(8);
  const __m128i nine = _mm_set1_epi32(9);
  int x = 0;
  for (; x + 16 <= width; x += 16) {
    const __m128i e8 = _mm_loadu_si128(reinterpret_cast<const __m128i*>(pe + x));
    const __m128i em1 = _mm_sub_epi8(e8, one8);  // e = 0 wraps to 255
    if (_mm_movemask_epi8(_mm_cmpeq_epi8(_mm_min_epu8(em1, eight8), em1)) != 0) {
      planes_to_float_scalar(pr, pg, pb, pe, x, x + 16, r, g, b);
      continue;
    }
    __m128i e[4];
    widen(e8, e);
    __m128 scale[4];
    for (int k = 0; k < 4; ++k) {
      const __m128i bits = _mm_slli_epi32(_mm_sub_epi32(e[k], nine), 23);
      scale[k] = _mm_castsi128_ps(_mm_andnot_si128(_mm_cmpeq_epi32(e[k], zero), bits));
    }
    convert_channel_block(pr + x, scale, r + x);
    convert_channel_block(pg + x, scale, g + x);
    convert_channel_block(pb + x, scale, b + x);
  }
  return x;
}
#endif


ScanOutcome need_more() { return {ScanStatus::kNeedMore, 0, false, ""}; }
ScanOutcome bad(const char* problem) { return {ScanStatus::kBad, 0, false, problem}; }

// Why: spans are at most 128 bytes; whole 16-byte blocks beat the `rep movs` GCC inlines for
// a variable-length memcpy/memset (the whole read ran 1.5× faster). They may overrun by up to
// 15 bytes (kSlack), into bytes that are decoded later or are spare.
void copy_span(std::uint8_t* dst, const std::uint8_t* src, int len) {
  for (int k = 0; k < len; k += 16) std::memcpy(dst + k, src + k, 16);
}
void fill_span(std::uint8_t* dst, std::uint8_t value, int len) {
  for (int k = 0; k < len; k += 16) std::memset(dst + k, value, 16);
}

// New style: after the (2, 2, hi, lo) marker, each of R, G, B, E as its own run-length record
// of chunks: count > 128 repeats the next byte count − 128 times, else count literal bytes.
// p must be readable kSlack bytes past n, planes writable kSlack bytes past 4 × width.
// Without Decode the records are only walked (planes untouched): scanline_extent's, with the
// same checks.
template <bool Decode>
ScanOutcome decode_new_style(const std::uint8_t* p, std::size_t n, int width,
                             std::uint8_t* planes) {
  std::size_t i = 4;
  for (int c = 0; c < 4; ++c) {
    std::uint8_t* dst = planes + c * std::size_t(width);
    int x = 0;
    while (x < width) {
      if (i >= n) return need_more();
      const int code = p[i++];
      if (code > 128) {
        const int count = code - 128;
        if (count > width - x) return bad("a run overflows the scanline");
        if (i >= n) return need_more();
        if constexpr (Decode) fill_span(dst + x, p[i], count);
        ++i;
        x += count;
      } else {
        if (code > width - x) return bad("a literal span overflows the scanline");
        if (n - i < std::size_t(code)) return need_more();
        if constexpr (Decode) copy_span(dst + x, p + i, code);
        i += code;
        x += code;
      }
    }
  }
  return {ScanStatus::kOk, i, true, ""};
}

// Old style and flat: four-byte pixels; after the first, a (1, 1, 1, n) pixel repeats the
// previous one n times, consecutive repeat pixels giving ever more significant count bytes.
ScanOutcome decode_old_style(const std::uint8_t* p, std::size_t n, int width,
                             std::uint8_t* planes) {
  const std::size_t w = width;
  std::size_t i = 0;
  std::size_t x = 0;
  int shift = 0;
  bool rle = false;
  while (x < w) {
    if (n - i < 4) return need_more();
    const std::uint8_t* px = p + i;
    i += 4;
    if (x > 0 && px[0] == 1 && px[1] == 1 && px[2] == 1) {
      // Why: past 5 count bytes (2^40) any nonzero count overflows; the cap keeps the shift
      // defined however many repeat pixels a hostile file chains.
      const std::uint64_t count = shift < 40 ? std::uint64_t{px[3]} << shift
                                             : (px[3] != 0 ? std::uint64_t{w} + 1 : 0);
      if (count > w - x) return bad("a repeat run overflows the scanline");
      for (int c = 0; c < 4; ++c) {
        std::uint8_t* plane = planes + c * w;
        std::memset(plane + x, plane[x - 1], count);
      }
      x += count;
      shift = std::min(shift + 8, 40);
      rle = true;
    } else {
      for (int c = 0; c < 4; ++c) planes[c * w + x] = px[c];
      ++x;
      shift = 0;
    }
  }
  return {ScanStatus::kOk, i, rle, ""};
}

}  // namespace

void rgbe_planes_to_float(const std::uint8_t* planes, int width, float* r, float* g, float* b) {
  const std::uint8_t* pr = planes;
  const std::uint8_t* pg = planes + width;
  const std::uint8_t* pb = planes + 2 * std::size_t(width);
  const std::uint8_t* pe = planes + 3 * std::size_t(width);
  int x = 0;
#if defined(__SSE2__)
  x = planes_to_float_sse2(pr, pg, pb, pe, width, r, g, b);
#endif
  planes_to_float_scalar(pr, pg, pb, pe, x, width, r, g, b);
}

namespace {

template <bool Decode>
ScanOutcome scanline(const std::uint8_t* p, std::size_t n, int width, std::uint8_t* planes) {
  if (n < 4) return need_more();
  // Why: a valid pixel always has a mantissa ≥ 128, so (2, 2, hi < 128, lo) marks new style.
  if (!(p[0] == 2 && p[1] == 2 && (p[2] & 0x80) == 0)) return decode_old_style(p, n, width, planes);
  if (((p[2] << 8) | p[3]) != width) return bad("its RLE length does not match the width");
  return decode_new_style<Decode>(p, n, width, planes);
}

}  // namespace

ScanOutcome decode_scanline(const std::uint8_t* p, std::size_t n, int width, std::uint8_t* planes) {
  return scanline<true>(p, n, width, planes);
}

ScanOutcome scanline_extent(const std::uint8_t* p, std::size_t n, int width, std::uint8_t* planes) {
  return scanline<false>(p, n, width, planes);
}

void encode_channel(const std::uint8_t* v, int width, std::vector<std::uint8_t>& out) {
  int j = 0;
  while (j < width) {
    int beg = j;
    int run = 0;
    while (beg < width) {
      int cnt = 1;
      while (cnt < kMaxRun && beg + cnt < width && v[beg + cnt] == v[beg]) ++cnt;
      if (cnt >= kMinRun) {
        run = cnt;
        break;
      }
      beg += cnt;
    }
    const int gap = beg - j;
    if (gap > 1 && gap < kMinRun && std::all_of(v + j, v + beg, [&](std::uint8_t c) {
          return c == v[j];
        })) {
      out.push_back(static_cast<std::uint8_t>(128 + gap));
      out.push_back(v[j]);
      j = beg;
    }
    while (j < beg) {
      const int len = std::min(beg - j, kMaxLiteral);
      out.push_back(static_cast<std::uint8_t>(len));
      out.insert(out.end(), v + j, v + j + len);
      j += len;
    }
    if (run > 0) {
      out.push_back(static_cast<std::uint8_t>(128 + run));
      out.push_back(v[beg]);
      j = beg + run;
    }
  }
}

}  // namespace probe::rgbe_detail
