// Reading and writing probes in any supported format, with the checks every tool applies:
// format sniffing, NaN/Inf and negative pixels, LDR refusal, and atomic outputs
// (docs/conventions.md, Command line).
#pragma once

#include "probe/io/codec.h"

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

namespace probe {

enum class NanPolicy { kError, kZero };

struct ReadOptions {
  int subimage = -1;           // EXR part / OIIO subimage; < 0: the first RGB one
  bool allow_ldr = false;      // accept 8/16-bit integer images (sRGB-decoded to linear)
  NanPolicy nan = NanPolicy::kError;
};

// What the pixel checks found. Locations are (x, y) pixel coordinates, y = 0 at the top.
struct PixelCensus {
  std::uint64_t nan = 0;
  std::uint64_t inf = 0;
  std::uint64_t negative = 0;  // set to 0
  int first_bad_x = -1, first_bad_y = -1;
  int first_negative_x = -1, first_negative_y = -1;
};

// A RowSource over any supported file, applying ReadOptions to every pixel it delivers.
// With NanPolicy::kError a NaN or Inf makes the read of the last row throw DataError naming the
// count and the first location (so the whole file is counted first); with kZero they become 0.
class CheckedSource final : public RowSource {
 public:
  CheckedSource(std::unique_ptr<RowSource> inner, std::string path, const ReadOptions& opt);
  ~CheckedSource() override;
  void read_rows(int n, float* r, float* g, float* b) override;
  int preferred_strip() const override { return inner_->preferred_strip(); }
  const PixelCensus& census() const { return census_; }
  const std::string& path() const { return path_; }

 private:
  std::unique_ptr<RowSource> inner_;
  std::string path_;
  ReadOptions opt_;
  PixelCensus census_;
  bool srgb_decode_ = false;
  std::string stdin_copy_;  // temporary file holding stdin, removed with the source
  friend std::unique_ptr<CheckedSource> open_image(const std::string&, const ReadOptions&);
};

// Opens path ("-" = standard input, copied to a temporary file) by its content, not its name:
// OpenEXR, Radiance RGBE and PFM directly, everything else through the OpenImageIO plugin.
// Throws IoError(66) when missing/unreadable, DataError(65) when empty, corrupt or not an image.
std::unique_ptr<CheckedSource> open_image(const std::string& path, const ReadOptions& opt);

// open_image + read everything. census, if given, receives the pixel checks' counts.
Image read_image(const std::string& path, const ReadOptions& opt, PixelCensus* census = nullptr);

// A file written under a temporary name in the target's directory (keeping its extension, so
// writers choose by it) and renamed over the target on commit(); removed if never committed.
// A symbolic link is followed: its final target is what gets replaced, and the link stays.
// "-", and a target that exists but is not a regular file (a device, a FIFO), are written
// through instead: the temporary (in $TMPDIR) is copied into it on commit, so that /dev/null
// stays a device and /dev/full reports its error (74).
class AtomicOutput {
 public:
  explicit AtomicOutput(std::string target);  // creates the temporary now: fails early (73)
  ~AtomicOutput();
  AtomicOutput(const AtomicOutput&) = delete;
  AtomicOutput& operator=(const AtomicOutput&) = delete;
  const std::string& temp_path() const { return temp_; }
  const std::string& target() const { return target_; }
  // Runs write(temp_path()); errors naming the temporary are rethrown naming the target.
  void write(const std::function<void(const std::string& temp)>& write);
  void commit();   // prepare(), then publish()
  void prepare();  // fsync and chmod to 0666 & ~umask: what can fail before the target changes
  void publish();  // rename over the target (or copy into the stream)
  bool written_through() const { return stream_; }
  // True when both would replace or write the same file (the same path once links and the
  // directory are resolved, or the same existing file by device and inode).
  bool same_destination(const AtomicOutput& other) const;

 private:
  std::string target_;  // as named
  std::string dest_;    // what is replaced: the target with symbolic links followed
  std::string key_;     // dest_ with its directory made canonical, for same_destination
  std::string temp_;
  bool stream_ = false;
  bool prepared_ = false;
  bool committed_ = false;
};

// Writes text (a lights document, a TSV) into out's temporary; does not commit.
void write_text(AtomicOutput& out, const std::string& text);

// The outputs of one run, committed all or none (docs/conventions.md): each is created when added,
// so an unwritable target fails before the work (73); two outputs that are the same file are
// refused (64); commit() first flushes every temporary to disk, then renames them in the order added,
// the written-through ones (standard output, devices) last. Destroyed uncommitted, it removes
// every temporary and no target changes. (A rename that fails after another succeeded cannot be
// undone; each renames within a directory where its temporary was just made.)
class OutputSet {
 public:
  // The output for `option` (named in errors, e.g. "--lights-out"); nullptr when target is empty.
  AtomicOutput* add(const std::string& target, const std::string& option);
  void commit();

 private:
  std::vector<std::unique_ptr<AtomicOutput>> outputs_;
  std::vector<std::string> options_;
};

// Removes the temporaries of every AtomicOutput not yet committed or destroyed, and the copy
// of standard input an open image holds (up to 32 at a time are tracked). Async-signal-safe: for a tool's SIGINT/SIGTERM handler, so that an
// interrupted run leaves neither its target nor a hidden temporary behind.
void unlink_pending_outputs() noexcept;

// Writes img to path atomically, the format chosen by the extension: .exr (OpenEXR), .hdr/.pic
// (RGBE), .pfm, anything else through the OpenImageIO plugin (.tif float, ...). "-" writes EXR
// to standard output, refused when it is a terminal. Returns notes for the user (e.g. half → float).
std::vector<std::string> write_image(const std::string& path, const Image& img,
                                     const WriteOptions& opt);
// The same into an AtomicOutput made earlier (so an unwritable target fails before the work);
// does not commit.
std::vector<std::string> write_image(AtomicOutput& out, const Image& img, const WriteOptions& opt);

// Threads the decoders may use (OpenEXR's pool, the RGBE converter, for_each_strip's
// read-ahead); 0 = one per core.
void set_io_threads(int threads);

// The lower-case extension of path without the dot ("" if none).
std::string extension_of(const std::string& path);

// True when a and b name the same existing file (same device and inode).
bool same_file(const std::string& a, const std::string& b);

}  // namespace probe
