// Undo and redo of the workbench's edits as a list of session values (a session is a few kB
// without its run), the unsaved-changes marker, and the list of recently used files.
#pragma once

#include <cstddef>
#include <filesystem>
#include <string>
#include <vector>

#include "felis/session.hpp"

namespace felis::workbench {

class EditHistory {
 public:
  explicit EditHistory(const Session& initial);

  // Records the session after an edit (what = e.g. "τ = 100"); drops everything redo would bring.
  void commit(const Session& edited, std::string what);
  // Starts over from this session (after opening a file); it counts as saved.
  void reset(const Session& initial);

  [[nodiscard]] bool can_undo() const { return index_ > 0; }
  [[nodiscard]] bool can_redo() const { return index_ + 1 < entries_.size(); }
  // The session before the last edit / after the next one. Call only when can_undo / can_redo.
  const Session& undo();
  const Session& redo();
  // What the next undo / redo changes ("" when none).
  [[nodiscard]] std::string undo_label() const;
  [[nodiscard]] std::string redo_label() const;

  [[nodiscard]] const Session& current() const { return entries_[index_].session; }
  [[nodiscard]] std::size_t size() const { return entries_.size(); }

  // The current entry is what the file on disk holds.
  void mark_saved() { saved_ = index_; }
  [[nodiscard]] bool modified() const { return saved_ != index_; }

 private:
  struct Entry {
    Session session;
    std::string what;
  };
  std::vector<Entry> entries_;
  std::size_t index_ = 0;
  std::size_t saved_ = 0;
};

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
