// The recent-files list.
#include "felis/workbench/history.hpp"
#include "felis/io/files.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <system_error>

namespace felis::workbench {

RecentFiles::RecentFiles(std::filesystem::path storage, std::size_t capacity)
    : storage_(std::move(storage)), capacity_(capacity) {
  if (storage_.empty()) return;
  for (std::string& line : read_lines()) {
    if (paths_.size() == capacity_) break;
    if (!line.empty() && std::find(paths_.begin(), paths_.end(), line) == paths_.end()) {
      paths_.push_back(std::move(line));
    }
  }
  if (!warning_.empty()) {
    // Whatever the file is, it is not ours to replace (a device, a FIFO, someone's session).
    warning_ = "recent files: " + storage_.string() + " " + warning_ + "; it is not used";
    storage_.clear();
  }
}

std::vector<std::string> RecentFiles::read_lines() {
  // Opened without blocking, so that a FIFO with no writer cannot hold up the start, and checked
  // on the descriptor, so that the file checked is the file read.
  const int fd = ::open(storage_.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) return {};  // missing (the first start) or unreadable: an empty list
  struct stat info {};
  std::string text;
  if (::fstat(fd, &info) != 0 || !S_ISREG(info.st_mode)) {
    warning_ = "is not a regular file";
  } else if (static_cast<std::size_t>(info.st_size) > kMaxRecentFileBytes) {
    warning_ = "is larger than 1 MiB";
  } else {
    // Read to at most one byte past the cap: a file that grows while it is read is refused too.
    text.resize(kMaxRecentFileBytes + 1);
    std::size_t size = 0;
    while (size < text.size()) {
      const ssize_t n = ::read(fd, text.data() + size, text.size() - size);
      if (n > 0) {
        size += static_cast<std::size_t>(n);
      } else if (n == 0 || errno != EINTR) {
        break;
      }
    }
    text.resize(size);
    if (size > kMaxRecentFileBytes) warning_ = "is larger than 1 MiB";
  }
  ::close(fd);
  if (!warning_.empty()) return {};
  std::vector<std::string> lines;
  std::size_t start = 0;
  for (std::size_t number = 1; start < text.size(); ++number) {
    std::size_t end = text.find('\n', start);
    if (end == std::string::npos) end = text.size();
    std::string line = text.substr(start, end - start);
    start = end + 1;
    if (number > kMaxRecentLines) {
      warning_ = "has more than " + std::to_string(kMaxRecentLines) + " lines";
    } else if (line.size() >= PATH_MAX) {
      warning_ = "has a line longer than PATH_MAX (line " + std::to_string(number) + ")";
    } else if (!line.empty() && (line.front() != '/' || line.find('\0') != std::string::npos)) {
      warning_ = "is not a list of absolute paths (line " + std::to_string(number) + ")";
    }
    if (!warning_.empty()) return {};
    lines.push_back(std::move(line));
  }
  return lines;
}

std::string RecentFiles::add(const std::filesystem::path& path) {
  std::error_code ec;
  std::filesystem::path absolute = std::filesystem::absolute(path, ec);
  const std::string text = (ec ? path : absolute.lexically_normal()).string();
  // One path a line: a name with a line break would read back as two lines that are not paths.
  if (text.find_first_of("\n\r") != std::string::npos) return {};
  paths_.erase(std::remove(paths_.begin(), paths_.end(), text), paths_.end());
  paths_.insert(paths_.begin(), text);
  if (paths_.size() > capacity_) paths_.resize(capacity_);
  if (storage_.empty()) return {};
  std::string content;
  for (const std::string& p : paths_) content += p + "\n";
  try {
    if (storage_.has_parent_path()) std::filesystem::create_directories(storage_.parent_path(), ec);
    io::write_file(storage_, content);
  } catch (const std::exception& e) {
    return std::string("could not remember recent files: ") + e.what();
  }
  return {};
}

}  // namespace felis::workbench
