#include "probe/core/text_file.h"

#include "probe/core/error.h"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <vector>

namespace probe {

void check_text_input(const std::string& path) {
  if (path == "-") return;
  struct stat st {};
  if (::stat(path.c_str(), &st) != 0) throw IoError(kExitNoInput, path, std::strerror(errno));
  if (S_ISDIR(st.st_mode)) throw IoError(kExitNoInput, path, "is a directory, not a file");
  if (::access(path.c_str(), R_OK) != 0) throw IoError(kExitNoInput, path, std::strerror(errno));
}

std::string read_text_file(const std::string& path, std::size_t max_bytes) {
  int fd = STDIN_FILENO;
  if (path != "-") {
    check_text_input(path);
    fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd < 0) throw IoError(kExitNoInput, path, std::strerror(errno));
  }
  std::string text;
  std::vector<char> buf(1 << 16);
  for (;;) {
    const ssize_t got = ::read(fd, buf.data(), buf.size());
    if (got == 0) break;
    if (got < 0) {
      if (errno == EINTR) continue;
      const int err = errno;
      if (fd != STDIN_FILENO) ::close(fd);
      throw IoError(kExitIo, path, std::string("read error: ") + std::strerror(err));
    }
    if (text.size() + static_cast<std::size_t>(got) > max_bytes) {
      if (fd != STDIN_FILENO) ::close(fd);
      throw DataError(path, "longer than the limit of " + std::to_string(max_bytes) + " bytes");
    }
    text.append(buf.data(), static_cast<std::size_t>(got));
  }
  if (fd != STDIN_FILENO) ::close(fd);
  return text;
}

void check_json_depth(const std::string& text, int max_depth, const std::string& path) {
  int depth = 0;
  bool in_string = false, escaped = false;
  for (const char c : text) {
    if (in_string) {
      if (escaped) escaped = false;
      else if (c == '\\') escaped = true;
      else if (c == '"') in_string = false;
    } else if (c == '"') {
      in_string = true;
    } else if (c == '[' || c == '{') {
      if (++depth > max_depth)
        throw DataError(path, "JSON nested deeper than the limit of " + std::to_string(max_depth) + " levels");
    } else if (c == ']' || c == '}') {
      --depth;
    }
  }
}

}  // namespace probe
