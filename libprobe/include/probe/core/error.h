// Typed errors thrown by libprobe; the CLI wrapper maps each to one exit status
// (docs/conventions.md). Every message names the file it is about when there is one.
#pragma once

#include <stdexcept>
#include <string>

namespace probe {

// Exit statuses of every tool (sysexits.h values; docs/conventions.md, man page EXIT STATUS).
enum ExitCode : int {
  kExitOk = 0,
  kExitCheckFailed = 1,
  kExitUsage = 64,
  kExitData = 65,
  kExitNoInput = 66,
  kExitInternal = 70,
  kExitCantCreate = 73,
  kExitIo = 74,
};

class Error : public std::runtime_error {
 public:
  Error(int exit_code, std::string path, const std::string& message)
      : std::runtime_error(path.empty() ? message : "\"" + path + "\": " + message),
        exit_code_(exit_code),
        path_(std::move(path)) {}
  int exit_code() const { return exit_code_; }
  const std::string& path() const { return path_; }

 private:
  int exit_code_;
  std::string path_;
};

// Conflicting or malformed options (64).
class UsageError : public Error {
 public:
  explicit UsageError(const std::string& message, std::string path = {})
      : Error(kExitUsage, std::move(path), message) {}
};

// The input exists but its content is unusable: corrupt, NaN, wrong layout (65).
class DataError : public Error {
 public:
  DataError(std::string path, const std::string& message)
      : Error(kExitData, std::move(path), message) {}
};

// Input missing or unreadable (66), output cannot be created (73), or other I/O failure (74).
class IoError : public Error {
 public:
  IoError(int exit_code, std::string path, const std::string& message)
      : Error(exit_code, std::move(path), message) {}
};

}  // namespace probe
