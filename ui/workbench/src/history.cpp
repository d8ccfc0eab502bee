// Undo/redo entries, the saved marker and the recent-files list.
#include "felis/workbench/history.hpp"

#include <algorithm>
#include <fstream>
#include <system_error>

namespace felis::workbench {

EditHistory::EditHistory(const Session& initial) {
  reset(initial);
}

void EditHistory::reset(const Session& initial) {
  entries_.clear();
  entries_.push_back({initial, ""});
  index_ = 0;
  saved_ = 0;
}

void EditHistory::commit(const Session& edited, std::string what) {
  entries_.resize(index_ + 1);
  // An edit that leaves the redo branch behind makes the saved state unreachable by undo alone
  // when it was on that branch.
  if (saved_ > index_) saved_ = static_cast<std::size_t>(-1);
  entries_.push_back({edited, std::move(what)});
  ++index_;
}

const Session& EditHistory::undo() {
  if (index_ > 0) --index_;
  return entries_[index_].session;
}

const Session& EditHistory::redo() {
  if (index_ + 1 < entries_.size()) ++index_;
  return entries_[index_].session;
}

std::string EditHistory::undo_label() const {
  return can_undo() ? entries_[index_].what : std::string();
}

std::string EditHistory::redo_label() const {
  return can_redo() ? entries_[index_ + 1].what : std::string();
}

RecentFiles::RecentFiles(std::filesystem::path storage, std::size_t capacity)
    : storage_(std::move(storage)), capacity_(capacity) {
  if (storage_.empty()) return;
  std::ifstream in(storage_);
  std::string line;
  while (std::getline(in, line) && paths_.size() < capacity_) {
    if (!line.empty() && std::find(paths_.begin(), paths_.end(), line) == paths_.end()) {
      paths_.push_back(line);
    }
  }
}

std::string RecentFiles::add(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  const std::string text = (ec ? path : absolute.lexically_normal()).string();
  paths_.erase(std::remove(paths_.begin(), paths_.end(), text), paths_.end());
  paths_.insert(paths_.begin(), text);
  if (paths_.size() > capacity_) paths_.resize(capacity_);
  if (storage_.empty()) return {};
  std::string content;
  for (const std::string& p : paths_) content += p + "\n";
  try {
    if (storage_.has_parent_path()) std::filesystem::create_directories(storage_.parent_path(), ec);
    write_file_atomic(storage_, content);
  } catch (const std::exception& e) {
    return std::string("could not remember recent files: ") + e.what();
  }
  return {};
}

}  // namespace felis::workbench
