// The list of recently used session files (undo, redo and the saved marker are the Document's).
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "felis/session/session.hpp"

namespace felis::workbench {

// The most recently opened or saved session files, newest first, kept in a small text file (one
// absolute path a line). A missing or unreadable file is an empty list. A file that is not one
// (not a regular file, over kMaxRecentFileBytes or kMaxRecentLines lines, a line longer than
// PATH_MAX or not an absolute path) is neither read nor ever written: warning() says why, and the
// workbench starts all the same.
class RecentFiles {
 public:
  static constexpr std::size_t kMaxRecentFileBytes = 1 << 20;  // 256 lines of PATH_MAX
  static constexpr std::size_t kMaxRecentLines = 256;

  explicit RecentFiles(std::filesystem::path storage, std::size_t capacity = 8);

  [[nodiscard]] const std::vector<std::string>& paths() const { return paths_; }
  // The file the list is written to ("" when none is kept).
  [[nodiscard]] const std::filesystem::path& storage() const { return storage_; }
  // Why the file was ignored ("" when it was read or did not exist).
  [[nodiscard]] const std::string& warning() const { return warning_; }
  // Moves path to the front and writes the list; a write failure is returned as a message.
  std::string add(const std::filesystem::path& path);

 private:
  // The lines of storage_; sets warning_ and returns nothing when the file is not a list.
  std::vector<std::string> read_lines();

  std::filesystem::path storage_;
  std::size_t capacity_;
  std::vector<std::string> paths_;
  std::string warning_;
};

}  // namespace felis::workbench
