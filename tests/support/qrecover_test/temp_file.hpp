// A fresh path in a directory of this process's own, for tests that write files.
#pragma once

#include <unistd.h>

#include <filesystem>
#include <string>

namespace qrecover_test {

/// `name` in the temporary directory `<prefix>-<pid>` (created), removed if it exists.
inline std::filesystem::path temp_file(const std::string& prefix, const char* name) {
  const std::filesystem::path dir =
      std::filesystem::temp_directory_path() / (prefix + "-" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  const std::filesystem::path file = dir / name;
  std::filesystem::remove(file);
  return file;
}

}  // namespace qrecover_test
