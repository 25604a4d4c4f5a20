#include "probe/io/image_io.h"

#include "probe/core/error.h"
#include "probe/io/exr_io.h"
#include "probe/core/number_format.h"
#include "probe/core/limits.h"
#include "probe/io/oiio_plugin.h"
#include "probe/io/pfm.h"
#include "probe/io/rgbe.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <vector>

namespace probe {
namespace {

// Why: the sRGB transfer function (IEC 61966-2-1) undoes the encoding of 8-bit images so that
// --allow-ldr gives scene-linear(ish) values; LDR probes are clipped anyway.
float srgb_to_linear(float v) {
  return v <= 0.04045f ? v / 12.92f : std::pow((v + 0.055f) / 1.055f, 2.4f);
}

std::string directory_of(const std::string& path) {
  const auto slash = path.rfind('/');
  if (slash == std::string::npos) return ".";
  if (slash == 0) return "/";
  return path.substr(0, slash);
}

std::string base_of(const std::string& path) {
  const auto slash = path.rfind('/');
  return slash == std::string::npos ? path : path.substr(slash + 1);
}

mode_t process_umask() {
  static const mode_t mask = [] {
    const mode_t m = umask(022);
    umask(m);
    return m;
  }();
  return mask;
}

// The temporaries this process may leave behind (AtomicOutputs' and the copy of standard
// input), for unlink_pending_outputs(): lock-free slots holding strdup'ed paths, so that a signal
// handler on any thread may read them at any moment. A path is never freed once tracked (a
// handler may hold it while it is untracked; a few bytes per output, for the process's life), so
// the handler can only ever unlink a name this process made.
constexpr int kPendingSlots = 32;
std::atomic<char*> g_pending[kPendingSlots];

void track_pending(const std::string& path) {
  char* copy = ::strdup(path.c_str());
  if (!copy) return;
  for (auto& slot : g_pending) {
    char* expected = nullptr;
    if (slot.compare_exchange_strong(expected, copy)) return;
  }
  std::free(copy);  // all slots taken: this one is not cleaned up on a signal
}

void untrack_pending(const std::string& path) {
  for (auto& slot : g_pending) {
    char* p = slot.load();
    if (p && path == p && slot.compare_exchange_strong(p, nullptr)) return;  // p leaks: see above
  }
}

// Copies standard input into a new temporary file; returns its path.
std::string copy_stdin() {
  const char* dir = std::getenv("TMPDIR");
  std::string tmpl = std::string(dir && *dir ? dir : "/tmp") + "/probe-stdin.XXXXXX";
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemp(name.data());
  if (fd < 0) throw IoError(kExitIo, "-", std::string("cannot buffer standard input: ") + strerror(errno));
  track_pending(name.data());
  std::vector<char> buf(1 << 20);
  for (;;) {
    const ssize_t got = ::read(STDIN_FILENO, buf.data(), buf.size());
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      ::close(fd);
      ::unlink(name.data());
      untrack_pending(name.data());
      throw IoError(kExitIo, "-", std::string("reading standard input: ") + strerror(err));
    }
    if (::write(fd, buf.data(), static_cast<std::size_t>(got)) != got) {
      const int err = errno;
      ::close(fd);
      ::unlink(name.data());
      untrack_pending(name.data());
      throw IoError(kExitIo, "-", std::string("buffering standard input: ") + strerror(err));
    }
  }
  ::close(fd);
  return name.data();
}

std::unique_ptr<RowSource> open_by_content(const std::string& file, const std::string& shown,
                                           int subimage) {
  struct stat st {};
  if (::stat(file.c_str(), &st) != 0)
    throw IoError(kExitNoInput, shown, std::strerror(errno));
  if (!S_ISREG(st.st_mode)) throw IoError(kExitNoInput, shown, "not a regular file");
  if (st.st_size == 0) throw DataError(shown, "empty file");
  unsigned char head[16] = {};
  std::size_t n = 0;
  {
    FILE* f = std::fopen(file.c_str(), "rb");
    if (!f) throw IoError(kExitNoInput, shown, std::strerror(errno));
    n = std::fread(head, 1, sizeof head, f);
    std::fclose(f);
  }
  try {
    if (looks_like_exr(head, n)) return open_exr(file, subimage);
    if (looks_like_rgbe(head, n)) return open_rgbe(file);
    if (looks_like_pfm(head, n)) return open_pfm(file);
    return format_plugin().open(file, subimage);
  } catch (Error& e) {
    if (e.path() == shown || shown == file) throw;
    // Re-attribute errors about the stdin copy to "-".
    throw Error(e.exit_code(), shown, std::string(e.what()).substr(e.path().size() + 4));
  }
}

}  // namespace

CheckedSource::CheckedSource(std::unique_ptr<RowSource> inner, std::string path,
                             const ReadOptions& opt)
    : inner_(std::move(inner)), path_(std::move(path)), opt_(opt) {
  width_ = inner_->width();
  height_ = inner_->height();
  const std::string too_big = pixel_limit_problem(width_, height_);
  if (!too_big.empty()) throw DataError(path_, too_big);
  meta_ = inner_->meta();
  // Why here: every tool reads its probes through this class, and a number the file got wrong
  // (inf, NaN, 0) would otherwise become NaN pixels or null JSON far from its cause.
  const auto check = [&](const std::optional<double>& v, const char* name, bool positive) {
    if (v && !(std::isfinite(*v) && (!positive || *v > 0.0)))
      throw DataError(path_, std::string("its ") + name + " is " + format_sig(*v, 6) + ", not a " +
                                 (positive ? "positive " : "") + "finite number");
  };
  check(meta_.nits_per_unit, "probe:nitsPerUnit", true);
  check(meta_.white_luminance, "whiteLuminance", true);
  check(meta_.radiance_exposure, "EXPOSURE", true);
  check(meta_.orientation_deg, "probe:orientation", false);
  const std::string& t = meta_.pixel_type;
  const bool integer = t == "uint8" || t == "uint16" || t == "int8" || t == "int16";
  if (integer && !opt_.allow_ldr)
    throw DataError(path_, "is a " + t + " (low dynamic range) image, not an HDR probe; "
                           "use --allow-ldr to read it anyway");
  srgb_decode_ = integer && t == "uint8";
}

CheckedSource::~CheckedSource() {
  inner_.reset();
  if (!stdin_copy_.empty()) {
    ::unlink(stdin_copy_.c_str());
    untrack_pending(stdin_copy_);
  }
}

namespace {

// True when every value is finite and ≥ 0: the common case. Why bits: as unsigned integers,
// exactly the floats with a clear sign bit and a finite exponent are below 0x7f800000, so one
// max over the strip (a loop the compiler vectorises) answers it; -0.0 goes to the slow path,
// which leaves it alone.
bool all_clean(const float* p, std::size_t count) {
  // Four independent maxima: the loop is not latency-bound even where it is not vectorised (-O2).
  std::uint32_t most[4] = {0, 0, 0, 0};
  std::size_t i = 0;
  for (; i + 4 <= count; i += 4) {
    std::uint32_t bits[4];
    std::memcpy(bits, p + i, sizeof bits);
    for (int q = 0; q < 4; ++q) most[q] = std::max(most[q], bits[q]);
  }
  for (; i < count; ++i) {
    std::uint32_t bits;
    std::memcpy(&bits, p + i, sizeof bits);
    most[0] = std::max(most[0], bits);
  }
  return std::max(std::max(most[0], most[1]), std::max(most[2], most[3])) < 0x7f800000u;
}

}  // namespace

void CheckedSource::read_rows(int n, float* r, float* g, float* b) {
  const int y0 = next_row_;
  inner_->read_rows(n, r, g, b);
  next_row_ += n;
  const std::size_t count = static_cast<std::size_t>(n) * width_;
  float* planes[3] = {r, g, b};
  for (float* p : planes) {
    if (!srgb_decode_ && all_clean(p, count)) continue;
    for (std::size_t i = 0; i < count; ++i) {
      float v = p[i];
      if (!std::isfinite(v)) {
        if (std::isnan(v)) ++census_.nan; else ++census_.inf;
        if (census_.first_bad_y < 0) {
          census_.first_bad_x = static_cast<int>(i % width_);
          census_.first_bad_y = y0 + static_cast<int>(i / width_);
        }
        p[i] = 0.0f;
      } else if (v < 0.0f) {
        ++census_.negative;
        if (census_.first_negative_y < 0) {
          census_.first_negative_x = static_cast<int>(i % width_);
          census_.first_negative_y = y0 + static_cast<int>(i / width_);
        }
        p[i] = 0.0f;
      } else if (srgb_decode_) {
        p[i] = srgb_to_linear(v);
      }
    }
  }
  const bool bad = census_.nan + census_.inf > 0;
  if (bad && opt_.nan == NanPolicy::kError && next_row_ == height_) {
    throw DataError(path_, std::to_string(census_.nan) + " NaN and " + std::to_string(census_.inf) +
                               " Inf channel values, the first at pixel (" +
                               std::to_string(census_.first_bad_x) + ", " +
                               std::to_string(census_.first_bad_y) +
                               "); use --nan zero to set them to 0");
  }
}

std::unique_ptr<CheckedSource> open_image(const std::string& path, const ReadOptions& opt) {
  if (path == "-") {
    const std::string copy = copy_stdin();
    try {
      auto src = std::make_unique<CheckedSource>(open_by_content(copy, "-", opt.subimage), "-", opt);
      src->stdin_copy_ = copy;
      return src;
    } catch (...) {
      ::unlink(copy.c_str());
      untrack_pending(copy);
      throw;
    }
  }
  return std::make_unique<CheckedSource>(open_by_content(path, path, opt.subimage), path, opt);
}

Image read_image(const std::string& path, const ReadOptions& opt, PixelCensus* census) {
  auto src = open_image(path, opt);
  Image img = read_all(*src);
  if (census) *census = src->census();
  return img;
}

void set_io_threads(int threads) {
  set_exr_threads(threads);
  set_rgbe_threads(threads);
  set_strip_threads(threads);
}

std::string extension_of(const std::string& path) {
  const std::string base = base_of(path);
  const auto dot = base.rfind('.');
  if (dot == std::string::npos || dot == 0) return "";
  std::string ext = base.substr(dot + 1);
  std::transform(ext.begin(), ext.end(), ext.begin(), [](unsigned char c) { return std::tolower(c); });
  return ext;
}

bool same_file(const std::string& a, const std::string& b) {
  struct stat sa {}, sb {};
  if (a == "-" || b == "-") return false;
  if (::stat(a.c_str(), &sa) != 0 || ::stat(b.c_str(), &sb) != 0) return false;
  return sa.st_dev == sb.st_dev && sa.st_ino == sb.st_ino;
}

void unlink_pending_outputs() noexcept {
  for (auto& slot : g_pending)
    if (char* p = slot.load()) ::unlink(p);
}

namespace {

std::string temp_directory() {
  const char* t = std::getenv("TMPDIR");
  return t && *t ? t : "/tmp";
}

// path with its symbolic links followed to the last name they lead to (which need not exist:
// a dangling link names the file to create). Why a loop, not realpath(3): realpath fails on a
// dangling link, and we want to replace the link's target, not the link.
std::string follow_links(const std::string& path) {
  std::string p = path;
  for (int hops = 0; hops < 40; ++hops) {  // Why 40: Linux's own limit (MAXSYMLINKS)
    struct stat st {};
    if (::lstat(p.c_str(), &st) != 0 || !S_ISLNK(st.st_mode)) return p;
    std::vector<char> buf(static_cast<std::size_t>(st.st_size > 0 ? st.st_size : 255) + 1);
    const ssize_t n = ::readlink(p.c_str(), buf.data(), buf.size());
    if (n < 0) throw IoError(kExitCantCreate, path, std::string("cannot follow the link: ") + strerror(errno));
    const std::string link(buf.data(), static_cast<std::size_t>(n));
    p = !link.empty() && link[0] == '/' ? link : directory_of(p) + "/" + link;
  }
  throw IoError(kExitCantCreate, path, "cannot create output: too many levels of symbolic links");
}

std::string replace_all(std::string s, const std::string& from, const std::string& to) {
  if (from.empty()) return s;
  for (std::size_t at = s.find(from); at != std::string::npos; at = s.find(from, at + to.size()))
    s.replace(at, from.size(), to);
  return s;
}

}  // namespace

AtomicOutput::AtomicOutput(std::string target) : target_(std::move(target)) {
  std::string dir, ext;
  if (target_ == "-") {
    stream_ = true;
    dest_ = key_ = "-";
    dir = temp_directory();
    ext = ".exr";
  } else {
    struct stat st {};
    if (::stat(target_.c_str(), &st) == 0) {
      if (S_ISDIR(st.st_mode)) throw IoError(kExitCantCreate, target_, "cannot create output: it is a directory");
      stream_ = !S_ISREG(st.st_mode);
    }
    // Why not follow a written-through target's links: /dev/stdout leads to /proc/self/fd/1,
    // whose link text ("pipe:[123]") names no file; open(2) follows it all the same.
    dest_ = stream_ ? target_ : follow_links(target_);
    char* real_dir = ::realpath(directory_of(dest_).c_str(), nullptr);
    key_ = real_dir ? std::string(real_dir) + "/" + base_of(dest_) : dest_;
    std::free(real_dir);
    dir = stream_ ? temp_directory() : directory_of(dest_);
    const std::string e = extension_of(target_);
    ext = e.empty() ? "" : "." + e;
  }
  // Hidden name with the real extension: OIIO picks writers by extension, and a glob such as
  // *.exr in a Makefile never sees the temporary.
  std::string tmpl = dir + "/." + (target_ == "-" ? std::string("probe-stdout") : base_of(dest_)) +
                     ".XXXXXX" + ext;
  std::vector<char> name(tmpl.begin(), tmpl.end());
  name.push_back('\0');
  const int fd = mkstemps(name.data(), static_cast<int>(ext.size()));
  if (fd < 0)
    throw IoError(kExitCantCreate, target_, std::string("cannot create output: ") + strerror(errno));
  ::close(fd);
  temp_ = name.data();
  track_pending(temp_);
}

AtomicOutput::~AtomicOutput() {
  if (!committed_ && !temp_.empty()) ::unlink(temp_.c_str());
  if (!committed_) untrack_pending(temp_);
}

void AtomicOutput::write(const std::function<void(const std::string& temp)>& write) {
  // Why: a writer's message names the file it wrote, our hidden temporary; the user knows the
  // target (or "-").
  const auto named = [&](const Error& e) { return replace_all(e.what(), temp_, target_); };
  try {
    write(temp_);
  } catch (const UsageError& e) {
    throw UsageError(named(e));
  } catch (const DataError& e) {
    throw DataError("", named(e));
  } catch (const Error& e) {
    throw IoError(e.exit_code(), "", named(e));
  }
}

bool AtomicOutput::same_destination(const AtomicOutput& other) const {
  return key_ == other.key_ || same_file(dest_, other.dest_);
}

void AtomicOutput::prepare() {
  if (prepared_ || stream_) {
    prepared_ = true;
    return;
  }
  const int fd = ::open(temp_.c_str(), O_RDONLY);
  if (fd < 0) throw IoError(kExitIo, target_, std::string("output vanished: ") + strerror(errno));
  if (::fsync(fd) != 0) {
    const int err = errno;
    ::close(fd);
    throw IoError(kExitIo, target_, std::string("fsync: ") + strerror(err));
  }
  ::fchmod(fd, 0666 & ~process_umask());
  ::close(fd);
  prepared_ = true;
}

void AtomicOutput::publish() {
  if (committed_) return;
  if (!stream_) {
    if (::rename(temp_.c_str(), dest_.c_str()) != 0)
      throw IoError(kExitCantCreate, target_, std::string("cannot rename into place: ") + strerror(errno));
    untrack_pending(temp_);  // (a signal in between unlinks a name that no longer exists)
    committed_ = true;
    return;
  }
  const int fd = ::open(temp_.c_str(), O_RDONLY);
  if (fd < 0) throw IoError(kExitIo, target_, std::string("output vanished: ") + strerror(errno));
  const int out = dest_ == "-" ? STDOUT_FILENO : ::open(dest_.c_str(), O_WRONLY | O_NOCTTY | O_CLOEXEC);
  if (out < 0) {
    const int err = errno;
    ::close(fd);
    throw IoError(kExitCantCreate, target_, std::string("cannot open output: ") + strerror(err));
  }
  const auto fail = [&](const std::string& what, int err) {
    ::close(fd);
    if (out != STDOUT_FILENO) ::close(out);
    throw IoError(kExitIo, target_, what + strerror(err));
  };
  std::vector<char> buf(1 << 20);
  for (;;) {
    const ssize_t got = ::read(fd, buf.data(), buf.size());
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      fail("reading back the output: ", errno);
    }
    ssize_t off = 0;
    while (off < got) {
      const ssize_t put = ::write(out, buf.data() + off, static_cast<std::size_t>(got - off));
      if (put < 0) {
        if (errno == EINTR) continue;
        fail(dest_ == "-" ? "writing standard output: " : "writing: ", errno);
      }
      off += put;
    }
  }
  ::close(fd);
  if (out != STDOUT_FILENO && ::close(out) != 0) fail("writing: ", errno);
  untrack_pending(temp_);
  ::unlink(temp_.c_str());
  committed_ = true;
}

void AtomicOutput::commit() {
  prepare();
  publish();
}

void write_text(AtomicOutput& out, const std::string& text) {
  out.write([&](const std::string& file) {
    FILE* f = std::fopen(file.c_str(), "wb");
    if (!f) throw IoError(kExitCantCreate, file, std::strerror(errno));
    const bool ok = std::fwrite(text.data(), 1, text.size(), f) == text.size();
    if (std::fclose(f) != 0 || !ok) throw IoError(kExitIo, file, "write failed");
  });
}

AtomicOutput* OutputSet::add(const std::string& target, const std::string& option) {
  if (target.empty()) return nullptr;
  auto out = std::make_unique<AtomicOutput>(target);
  for (std::size_t n = 0; n < outputs_.size(); ++n)
    if (out->same_destination(*outputs_[n]))
      throw UsageError(option + " " + target + " and " + options_[n] + " " + outputs_[n]->target() +
                       " are the same file: the second would overwrite the first");
  outputs_.push_back(std::move(out));
  options_.push_back(option);
  return outputs_.back().get();
}

void OutputSet::commit() {
  for (auto& o : outputs_) o->prepare();
  for (auto& o : outputs_)
    if (!o->written_through()) o->publish();
  for (auto& o : outputs_)
    if (o->written_through()) o->publish();
}

std::vector<std::string> write_image(AtomicOutput& out, const Image& img, const WriteOptions& opt) {
  const std::string ext = out.target() == "-" ? "exr" : extension_of(out.target());
  if (ext == "png" || ext == "jpg" || ext == "jpeg")
    throw UsageError("." + ext + " is a display format: write a preview instead", out.target());
  if (ext.empty())
    throw UsageError("the output name has no extension to choose a format by", out.target());
  std::vector<std::string> notes;
  out.write([&](const std::string& file) {
    if (ext == "exr") notes = write_exr(file, img, opt);
    else if (ext == "hdr" || ext == "pic" || ext == "rgbe") write_rgbe(file, img);
    else if (ext == "pfm") write_pfm(file, img);
    else format_plugin().write(file, img, opt);
  });
  return notes;
}

std::vector<std::string> write_image(const std::string& path, const Image& img,
                                     const WriteOptions& opt) {
  if (path == "-" && ::isatty(STDOUT_FILENO))
    throw UsageError("refusing to write a binary image to a terminal", "-");
  AtomicOutput out(path);
  auto notes = write_image(out, img, opt);
  out.commit();
  return notes;
}

}  // namespace probe
