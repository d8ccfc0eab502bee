// The folder a headless script writes into (`felis gui --script S --out DIR`): every file the
// script makes the workbench write must resolve inside it, after `..` and symlinks.
#pragma once

#include <filesystem>
#include <string>

namespace felis::workbench {

class OutDir {
 public:
  OutDir() = default;  // no folder: writes go anywhere (the interactive workbench)
  // option: how messages name the folder ("--out" for scripts, "--root" for `felis serve`).
  explicit OutDir(std::filesystem::path root, std::string option = "--out");

  [[nodiscard]] bool confined() const { return !root_.empty(); }
  [[nodiscard]] const std::filesystem::path& root() const { return root_; }

  // Why writing the file `path` (opened as the OS opens it: relative to the working directory)
  // would leave the folder, as a message naming path, the folder and the symlink that leads out;
  // "" when it stays inside or nothing is confined. Every symlink on the way counts, also one
  // whose target does not exist yet (a writer could follow it).
  [[nodiscard]] std::string outside(const std::filesystem::path& path) const;
  // The absolute path the OS would open for path, every symlink followed: two paths name the
  // same file when these are equal.
  [[nodiscard]] static std::filesystem::path resolved(const std::filesystem::path& path);
  // Checks path, then creates the folders up to its parent; throws std::runtime_error with the
  // message of outside() or of the failed mkdir.
  void prepare(const std::filesystem::path& path) const;

 private:
  std::filesystem::path root_;
  std::string option_;
};

}  // namespace felis::workbench
