// Where a path leads once `..` and symlinks are resolved, and whether that stays inside a script's
// --out folder.
#include "felis/workbench/out_dir.hpp"

#include <cstddef>
#include <deque>
#include <stdexcept>
#include <system_error>
#include <utility>
#include <vector>

namespace felis::workbench {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxLinks = 40;  // Linux's MAXSYMLINKS: more is a loop to the kernel too

struct Resolution {
  fs::path path;         // absolute, every symlink followed, `.` and `..` gone
  fs::path link;         // the first symlink followed that sits inside `inside` ("" when none)
  fs::path link_target;  // what that link holds, as stored
  bool loop = false;     // more than kMaxLinks symlinks
};

// True when path is root or below it (below only, with strictly).
bool within(const fs::path& path, const fs::path& root, bool strictly) {
  auto part = path.begin();
  for (const fs::path& r : root) {
    if (part == path.end() || *part != r) return false;
    ++part;
  }
  return !strictly || part != path.end();
}

// given resolved the way the kernel resolves it when the file is opened: each symlink followed
// (also one whose target is missing, which a writer could create), `..` going to the parent of
// what has been resolved so far, components that do not exist yet taken as written. The first
// symlink met inside `inside` is named as `given` spells it when it is one of given's own
// components, else by its resolved path.
Resolution resolve(const fs::path& given, const fs::path& inside) {
  Resolution r;
  std::error_code ec;
  fs::path absolute = fs::absolute(given, ec);
  if (ec) absolute = given;
  const std::vector<fs::path> parts(absolute.begin(), absolute.end());
  const std::vector<fs::path> given_parts(given.begin(), given.end());
  const std::size_t offset = parts.size() - std::min(parts.size(), given_parts.size());
  // (component, its index in parts; none for components read from a link)
  constexpr std::size_t kFromLink = static_cast<std::size_t>(-1);
  std::deque<std::pair<fs::path, std::size_t>> rest;
  for (std::size_t i = 0; i < parts.size(); ++i) rest.emplace_back(parts[i], i);
  fs::path done = absolute.root_path();
  if (!rest.empty() && rest.front().first == done) rest.pop_front();
  int followed = 0;
  while (!rest.empty()) {
    const auto [part, index] = rest.front();
    rest.pop_front();
    if (part.empty() || part == ".") continue;
    if (part == "..") {
      done = done.parent_path();
      continue;
    }
    fs::path next = done / part;
    const fs::file_status status = fs::symlink_status(next, ec);
    if (ec || !fs::is_symlink(status)) {
      done = std::move(next);
      continue;
    }
    const fs::path target = fs::read_symlink(next, ec);
    if (ec) {
      done = std::move(next);
      continue;
    }
    if (++followed > kMaxLinks) {
      r.loop = true;
      r.path = std::move(next);
      return r;
    }
    if (r.link.empty() && !inside.empty() && within(done, inside, false)) {
      if (index != kFromLink && index >= offset) {
        for (std::size_t j = 0; j <= index - offset; ++j) r.link /= given_parts[j];
      } else {
        r.link = next;
      }
      r.link_target = target;
    }
    if (target.is_absolute()) done = target.root_path();
    const std::vector<fs::path> target_parts(target.begin(), target.end());
    for (auto it = target_parts.rbegin(); it != target_parts.rend(); ++it) {
      if (target.is_absolute() && *it == target.root_path()) continue;
      rest.emplace_front(*it, kFromLink);
    }
  }
  r.path = std::move(done);
  return r;
}

}  // namespace

OutDir::OutDir(fs::path root, std::string option)
    : root_(std::move(root)), option_(std::move(option)) {}

std::string OutDir::outside(const fs::path& path) const {
  if (!confined()) return {};
  const Resolution root = resolve(root_, {});
  const Resolution file = resolve(path, root.path);
  if (root.loop || file.loop) {
    return path.string() + " cannot be resolved: too many levels of symbolic links";
  }
  if (within(file.path, root.path, true)) return {};
  if (!file.link.empty()) {
    return path.string() + " leaves " + option_ + " " + root_.string() + ": " + file.link.string() +
           " is a symlink to " + file.link_target.string();
  }
  return path.string() + " is outside " + option_ + " " + root_.string();
}

fs::path OutDir::resolved(const fs::path& path) {
  return resolve(path, {}).path;
}

void OutDir::prepare(const fs::path& path) const {
  if (std::string why = outside(path); !why.empty()) throw std::runtime_error(why);
  const fs::path parent = path.parent_path();
  if (parent.empty()) return;
  std::error_code ec;
  fs::create_directories(parent, ec);
  if (ec) {
    throw std::runtime_error("cannot create the folder " + parent.string() + ": " + ec.message());
  }
}

}  // namespace felis::workbench
