// The safe writer, the capped reader and the session lock (felis/io/files.hpp).
//
// [SECTION] helpers   [SECTION] identities   [SECTION] reading   [SECTION] writing
// [SECTION] folders   [SECTION] locks
#include "felis/io/files.hpp"

#include <fcntl.h>
#include <poll.h>
#include <sys/file.h>
#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>
#include <system_error>

namespace felis::io {

namespace fs = std::filesystem;

// [SECTION] helpers
namespace {

[[noreturn]] void fail(const fs::path& path, const std::string& message) {
  throw SessionError(path.string(), "", message);
}

std::string errno_text(int error) {
  return std::strerror(error);
}

// "a FIFO", "a character device", … for what stat says a file is.
std::string kind_of(mode_t mode) {
  if (S_ISDIR(mode)) return "a directory";
  if (S_ISCHR(mode)) return "a character device";
  if (S_ISBLK(mode)) return "a block device";
  if (S_ISFIFO(mode)) return "a FIFO";
  if (S_ISSOCK(mode)) return "a socket";
  if (S_ISLNK(mode)) return "a symbolic link";
  return "not a regular file";
}

std::string size_text(std::size_t bytes) {
  std::ostringstream out;
  if (bytes >= (std::size_t{1} << 20)) {
    out << (bytes >> 20) << " MiB";
  } else if (bytes >= 1024) {
    out << (bytes >> 10) << " KiB";
  } else {
    out << bytes << " bytes";
  }
  return out.str();
}

fs::path folder_of(const fs::path& path) {
  return path.parent_path().empty() ? fs::path(".") : path.parent_path();
}

// ".NAME<suffix>" beside path, e.g. the template ".s.json.tmp-XXXXXX" (appended piecewise: GCC 12
// warns falsely about "." + string, -Wrestrict).
std::string hidden_beside(const fs::path& path, const char* suffix) {
  std::string name = ".";
  name += path.filename().string();
  name += suffix;
  return (folder_of(path) / name).string();
}

// The checks of an output path that do not depend on the folder, its owner's included (a file
// owned by someone else is refused when we are not root: replacing it would hand it to us);
// returns the replaced file's status (st_mode 0 when there is none).
struct stat checked_target(const fs::path& path, const Inputs& inputs) {
  struct stat st {};
  if (path.empty()) fail(path, "cannot write: no file name given");
  const std::string name = path.string();
  if (::lstat(name.c_str(), &st) != 0) {
    if (errno != ENOENT) fail(path, "cannot write: " + errno_text(errno));
    st = {};
    return st;
  }
  if (S_ISDIR(st.st_mode)) fail(path, "cannot write: is a directory");
  if (S_ISLNK(st.st_mode)) {
    std::error_code ec;
    const fs::path target = fs::read_symlink(path, ec);
    fail(path, "cannot write: is a symbolic link" +
                   (ec ? std::string() : " (to " + target.string() + ")") +
                   "; felis replaces files, not links: write to the file itself");
  }
  if (!S_ISREG(st.st_mode)) {
    fail(path, "cannot write: is " + kind_of(st.st_mode) + "; felis writes only regular files");
  }
  const FileId id{st.st_dev, st.st_ino};
  for (const FileId& input : inputs) {
    if (input == id) fail(path, "cannot write: is this command's input; choose another name");
  }
  if (::geteuid() != 0 && st.st_uid != ::geteuid()) {
    fail(path, "cannot write: the file belongs to user " + std::to_string(st.st_uid) +
                   ", and replacing it would make it ours; write to another name");
  }
  return st;
}

void check_folder(const fs::path& path) {
  const fs::path folder = folder_of(path);
  struct stat st {};
  if (::stat(folder.c_str(), &st) != 0 || !S_ISDIR(st.st_mode)) {
    fail(path, "cannot write: the folder " + folder.string() + " does not exist");
  }
  // A save writes a temporary file in the folder and renames it: say so now, not after the run.
  if (::access(folder.c_str(), W_OK | X_OK) != 0) {
    fail(path, "cannot write in the folder " + folder.string() + ": " + errno_text(errno));
  }
}

void fsync_folder(const fs::path& folder) {
  // Makes the rename itself durable; a failure here leaves a complete file, so it is not an error.
  const int dir = ::open(folder.c_str(), O_RDONLY | O_DIRECTORY | O_CLOEXEC);
  if (dir >= 0) {
    ::fsync(dir);
    ::close(dir);
  }
}

// Reads fd to its end, at most max_bytes; a pipe that sends nothing for 30 s is refused.
std::string read_all(int fd, const fs::path& path, std::size_t max_bytes, std::string_view what,
                     bool stream) {
  std::string text;
  char buffer[1 << 16];
  // A stream stays non-blocking: a FIFO no writer ever opened reads as its end at once, and one
  // whose writer is silent is waited for with poll, at most 30 s at a time.
  for (;;) {
    const ssize_t n = ::read(fd, buffer, sizeof buffer);
    if (n == 0) break;
    if (n < 0) {
      if (errno == EINTR) continue;
      if (stream && (errno == EAGAIN || errno == EWOULDBLOCK)) {
        pollfd p{fd, POLLIN, 0};
        const int ready = ::poll(&p, 1, 30'000);
        if (ready == 0) fail(path, "cannot read: nothing arrived for 30 s");
        continue;
      }
      fail(path, "cannot read: " + errno_text(errno));
    }
    if (text.size() + static_cast<std::size_t>(n) > max_bytes) {
      fail(path, "cannot read: larger than " + size_text(max_bytes) + ", the most " +
                     std::string(what) + " may hold");
    }
    text.append(buffer, static_cast<std::size_t>(n));
  }
  return text;
}

// Opens path for reading without blocking (a FIFO with no writer must not hang) and checks what it
// is. Returns the descriptor, blocking again, and the file's status.
int open_for_reading(const fs::path& path, std::size_t max_bytes, std::string_view what,
                     struct stat& st) {
  const std::string name = path.string();
  const int fd = ::open(name.c_str(), O_RDONLY | O_NONBLOCK | O_CLOEXEC | O_NOCTTY);
  if (fd < 0) {
    if (errno == EISDIR) fail(path, "cannot read: is a directory");
    fail(path, "cannot read: " + errno_text(errno));
  }
  if (::fstat(fd, &st) != 0) {
    const int saved = errno;
    ::close(fd);
    fail(path, "cannot read: " + errno_text(saved));
  }
  if (S_ISDIR(st.st_mode)) {
    ::close(fd);
    fail(path, "cannot read: is a directory");
  }
  if (!S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    ::close(fd);
    fail(path, "cannot read: is " + kind_of(st.st_mode) + ", not " + std::string(what));
  }
  if (S_ISREG(st.st_mode) && static_cast<std::size_t>(st.st_size) > max_bytes) {
    ::close(fd);
    fail(path, "cannot read: " + size_text(static_cast<std::size_t>(st.st_size)) +
                   " is larger than " + size_text(max_bytes) + ", the most " + std::string(what) +
                   " may hold");
  }
  if (!S_ISFIFO(st.st_mode)) ::fcntl(fd, F_SETFL, ::fcntl(fd, F_GETFL) & ~O_NONBLOCK);
  return fd;
}

}  // namespace

// [SECTION] identities
std::optional<FileId> file_id(const fs::path& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileId{st.st_dev, st.st_ino};
}

// [SECTION] reading
ReadResult read_file(const fs::path& path, std::size_t max_bytes, std::string_view what) {
  struct stat st {};
  const int fd = open_for_reading(path, max_bytes, what, st);
  ReadResult result;
  result.id = {st.st_dev, st.st_ino};
  try {
    result.text = read_all(fd, path, max_bytes, what, S_ISFIFO(st.st_mode));
  } catch (...) {
    ::close(fd);
    throw;
  }
  ::close(fd);
  return result;
}

// [SECTION] writing
void check_output(const fs::path& path, const Inputs& inputs) {
  checked_target(path, inputs);
  check_folder(path);
}

AtomicFile::AtomicFile(fs::path path, Inputs inputs)
    : path_(std::move(path)), inputs_(std::move(inputs)) {
  check_output(path_, inputs_);
  std::string temp = hidden_beside(path_, ".tmp-XXXXXX");
  // mkostemp creates with O_EXCL: a link or file planted at the name is never opened.
  fd_ = ::mkostemp(temp.data(), O_CLOEXEC);
  if (fd_ < 0) {
    fail(path_, "cannot create a temporary file in " + folder_of(path_).string() + ": " +
                    errno_text(errno));
  }
  temporary_ = temp;
}

AtomicFile::~AtomicFile() {
  if (!committed_) discard();
}

void AtomicFile::discard() noexcept {
  if (fd_ >= 0) ::close(fd_);
  fd_ = -1;
  if (!temporary_.empty()) ::unlink(temporary_.c_str());
  temporary_.clear();
}

void AtomicFile::write(std::string_view bytes) {
  if (fd_ < 0) fail(path_, "cannot write: the file is already closed");
  std::size_t written = 0;
  while (written < bytes.size()) {
    const ssize_t n = ::write(fd_, bytes.data() + written, bytes.size() - written);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int saved = errno;
      discard();
      fail(path_, "cannot write: " + errno_text(saved));
    }
    written += static_cast<std::size_t>(n);
  }
}

void AtomicFile::commit() {
  if (fd_ < 0) fail(path_, "cannot write: the file is already closed");
  auto abandon = [&](const std::string& what, int error) {
    discard();
    fail(path_, what + ": " + errno_text(error));
  };
  // Checked again now: what the target is may have changed during a long run.
  struct stat existing {};
  try {
    existing = checked_target(path_, inputs_);
  } catch (...) {
    discard();
    throw;
  }
  // Keep the permissions and owner of the file being replaced; a new file gets rw-r--r--.
  const mode_t mode = existing.st_mode != 0 ? (existing.st_mode & 07777) : 0644;
  if (existing.st_mode != 0 && ::geteuid() == 0 &&
      (existing.st_uid != ::geteuid() || existing.st_gid != ::getegid()) &&
      ::fchown(fd_, existing.st_uid, existing.st_gid) != 0) {
    abandon("cannot keep the owner of the file", errno);
  }
  close_for_commit(mode);
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) abandon("cannot replace the file", errno);
  committed_ = true;
  temporary_.clear();
  fsync_folder(folder_of(path_));
}

// The written file made durable and closed: mode, fsync, close (a failure discards it).
void AtomicFile::close_for_commit(mode_t mode) {
  auto abandon = [&](const std::string& what, int error) {
    discard();
    fail(path_, what + ": " + errno_text(error));
  };
  if (::fchmod(fd_, mode) != 0) abandon("cannot set the permissions of the temporary file", errno);
  if (::fsync(fd_) != 0) abandon("cannot write", errno);
  const int fd = fd_;
  fd_ = -1;
  if (::close(fd) != 0) abandon("cannot write", errno);
}

bool AtomicFile::commit_new(const fs::path& target) {
  if (committed_ || temporary_.empty()) fail(target, "cannot write: the file is already closed");
  if (folder_of(target) != folder_of(path_)) {
    discard();
    fail(target, "cannot write: not in the folder of " + path_.string());
  }
  if (fd_ >= 0) close_for_commit(0644);
  if (::renameat2(AT_FDCWD, temporary_.c_str(), AT_FDCWD, target.c_str(), RENAME_NOREPLACE) != 0) {
    const int error = errno;
    if (error == EEXIST) return false;
    discard();
    fail(target, "cannot write: " + errno_text(error));
  }
  path_ = target;
  committed_ = true;
  temporary_.clear();
  fsync_folder(folder_of(path_));
  return true;
}

fs::path write_new_file(const fs::path& first, std::string_view bytes, int max_names) {
  AtomicFile file(first);
  file.write(bytes);
  const fs::path stem = first.stem();
  const fs::path extension = first.extension();
  for (int k = 1; k <= max_names; ++k) {
    fs::path name = first;
    if (k > 1) name.replace_filename(stem.string() + "-" + std::to_string(k) + extension.string());
    if (file.commit_new(name)) return name;
  }
  fail(first, "cannot write: " + first.filename().string() + " and the names " + stem.string() +
                  "-2" + extension.string() + " … " + stem.string() + "-" +
                  std::to_string(max_names) + extension.string() + " beside it are all taken");
}

void write_file(const fs::path& path, std::string_view bytes, const Inputs& inputs) {
  AtomicFile file(path, inputs);
  file.write(bytes);
  file.commit();
}

// [SECTION] folders
void AtomicFolder::check(const fs::path& path, bool (*ours)(const std::string& name)) {
  if (path.empty()) fail(path, "cannot write: no folder name given");
  // "out/" names the folder "out".
  const fs::path folder = path.filename().empty() ? path.parent_path() : path;
  check_folder(folder);  // the folder it goes in, as for a file
  AtomicFolder probe;
  probe.path_ = folder;
  probe.ours_ = ours;
  probe.committed_ = true;
  probe.check_target();
}

AtomicFolder::AtomicFolder(fs::path path, bool (*ours)(const std::string& name))
    : path_(std::move(path)), ours_(ours) {
  check(path_, ours_);
  if (path_.filename().empty()) path_ = path_.parent_path();
  const fs::path parent = folder_of(path_);
  std::string temp = hidden_beside(path_, ".tmp-XXXXXX");
  if (::mkdtemp(temp.data()) == nullptr) {
    fail(path_,
         "cannot create a temporary folder in " + parent.string() + ": " + errno_text(errno));
  }
  temporary_ = temp;
}

AtomicFolder::~AtomicFolder() {
  if (committed_ || temporary_.empty()) return;
  std::error_code ec;
  fs::remove_all(temporary_, ec);
}

void AtomicFolder::check_target() const {
  struct stat st {};
  if (::lstat(path_.c_str(), &st) != 0) {
    if (errno == ENOENT) return;
    fail(path_, "cannot write: " + errno_text(errno));
  }
  if (S_ISLNK(st.st_mode)) {
    fail(path_, "cannot write: is a symbolic link; felis replaces folders, not links");
  }
  if (!S_ISDIR(st.st_mode)) {
    fail(path_, "cannot write frames: is " +
                    (S_ISREG(st.st_mode) ? std::string("a file") : kind_of(st.st_mode)) +
                    ", not a folder");
  }
  std::error_code ec;
  for (const auto& entry : fs::directory_iterator(path_, ec)) {
    const std::string name = entry.path().filename().string();
    if (!entry.is_regular_file(ec) || entry.is_symlink(ec) || !ours_(name)) {
      fail(path_, "cannot write frames: the folder holds \"" + name +
                      "\", which is not a frame of an earlier run; give an empty or new folder");
    }
  }
  if (ec) fail(path_, "cannot read the folder: " + ec.message());
}

void AtomicFolder::commit() {
  check_target();
  std::error_code ec;
  const fs::path parent = folder_of(path_);
  fs::path old;
  if (fs::exists(fs::symlink_status(path_, ec))) {
    std::string name = hidden_beside(path_, ".old-XXXXXX");
    if (::mkdtemp(name.data()) == nullptr) {
      fail(path_, "cannot write: cannot make room for the new frames: " + errno_text(errno));
    }
    old = name;
    // rename(2) replaces an empty folder: the old frames move aside in one step.
    if (::rename(path_.c_str(), old.c_str()) != 0) {
      const int saved = errno;
      ::rmdir(old.c_str());
      fail(path_, "cannot write: cannot move the old frames aside: " + errno_text(saved));
    }
  }
  if (::rename(temporary_.c_str(), path_.c_str()) != 0) {
    const int saved = errno;
    if (!old.empty()) ::rename(old.c_str(), path_.c_str());
    fail(path_, "cannot write: " + errno_text(saved));
  }
  committed_ = true;
  if (!old.empty()) fs::remove_all(old, ec);
  fsync_folder(parent);
}

// [SECTION] locks
namespace {

// The pid holding a flock on the file (device, inode), from /proc/locks; 0 when unknown.
long lock_holder(const struct stat& st) {
  std::ifstream locks("/proc/locks");
  std::string line;
  while (std::getline(locks, line)) {
    // "1: FLOCK  ADVISORY  WRITE 1234 08:01:5678 0 EOF"
    std::istringstream fields(line);
    std::string number, type, advisory, mode, device;
    long pid = 0;
    if (!(fields >> number >> type)) continue;
    if (type == "->") continue;  // a waiter
    if (!(fields >> advisory >> mode >> pid >> device)) continue;
    unsigned major_number = 0, minor_number = 0;
    unsigned long inode = 0;
    if (std::sscanf(device.c_str(), "%x:%x:%lu", &major_number, &minor_number, &inode) != 3) {
      continue;
    }
    if (type == "FLOCK" && inode == st.st_ino && major_number == major(st.st_dev) &&
        minor_number == minor(st.st_dev)) {
      return pid;
    }
  }
  return 0;
}

std::string command_line_of(long pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/cmdline", std::ios::binary);
  std::string text, argument;
  while (std::getline(in, argument, '\0') && text.size() < 200) {
    if (!text.empty()) text += ' ';
    text += argument;
  }
  if (text.size() > 200) text = text.substr(0, 200) + "…";
  return printable(text);
}

}  // namespace

FileLock::FileLock(fs::path path, std::size_t max_bytes, std::string_view what)
    : path_(std::move(path)) {
  // A file replaced between open and flock would be the wrong one: lock, then check the path
  // still names what was locked, else try the new file.
  for (int attempt = 0; attempt < 100; ++attempt) {
    struct stat st {};
    const int fd = open_for_reading(path_, max_bytes, what, st);
    if (::flock(fd, LOCK_EX | LOCK_NB) != 0) {
      const int saved = errno;
      const long holder = saved == EWOULDBLOCK ? lock_holder(st) : 0;
      ::close(fd);
      if (saved != EWOULDBLOCK) fail(path_, "cannot lock: " + errno_text(saved));
      std::string who = "another process";
      if (holder > 0) {
        const std::string command = command_line_of(holder);
        who = "process " + std::to_string(holder) + (command.empty() ? "" : " (" + command + ")");
      }
      fail(path_,
           "is being optimised by " + who + "; wait for it to finish, or write elsewhere with -o");
    }
    struct stat now {};
    if (::stat(path_.c_str(), &now) == 0 && now.st_dev == st.st_dev && now.st_ino == st.st_ino) {
      fd_ = fd;
      content_.id = {st.st_dev, st.st_ino};
      try {
        content_.text = read_all(fd_, path_, max_bytes, what, S_ISFIFO(st.st_mode));
      } catch (...) {
        ::close(fd_);
        fd_ = -1;
        throw;
      }
      return;
    }
    ::close(fd);
  }
  fail(path_, "cannot lock: the file keeps being replaced");
}

FileLock::~FileLock() {
  if (fd_ >= 0) ::close(fd_);
}

}  // namespace felis::io
