// Files as Felis touches them. Every file Felis writes goes through one safe writer: a temporary
// file created exclusively in the target's folder (never following a link planted at its name),
// written, fsynced and renamed over the target, which must be a regular file or absent — never a
// link, a device, a FIFO, a folder, or one of the command's own inputs. Every file Felis reads is
// read with a stated cap. A run that rewrites a session holds a lock on it.
// Every failure is a SessionError naming the file (exit code 2 in the felis command).
//
// [SECTION] identities   [SECTION] reading   [SECTION] writing   [SECTION] folders   [SECTION]
// locks
#pragma once

#include <sys/types.h>

#include <cstddef>
#include <filesystem>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include "felis/io/error.hpp"

namespace felis::io {

// [SECTION] identities
// A file's identity (device and inode): two paths name one file when their identities are equal.
struct FileId {
  dev_t device = 0;
  ino_t inode = 0;
  friend bool operator==(const FileId&, const FileId&) = default;
};

// The identity of the file path names (following links), or nullopt when there is none.
std::optional<FileId> file_id(const std::filesystem::path& path);

// The files an output must never replace: the command's inputs.
using Inputs = std::vector<FileId>;

// [SECTION] reading
// The caps on what Felis reads (bytes). A session holds at most 1,000,000 iterations of history
// (≈ 40 MB written), so 64 MiB leaves room; a script or a study's result file is far smaller.
inline constexpr std::size_t kMaxSessionBytes = std::size_t{64} << 20;
inline constexpr std::size_t kMaxSmallFileBytes = std::size_t{16} << 20;

// What a read gave: the bytes and the identity of the file they came from.
struct ReadResult {
  std::string text;
  FileId id;
};

// Reads the whole file at path, at most max_bytes of it. A regular file larger than that is
// refused before anything is read; a FIFO or pipe (`<(…)`) is read to its end with the same cap
// (one with no writer reads as empty; one whose writer sends nothing for 30 s is refused);
// folders, devices and sockets are refused. `what` names the kind of file in the messages
// ("a session", "a script"). Throws SessionError(path, "", "cannot read: …").
ReadResult read_file(const std::filesystem::path& path, std::size_t max_bytes,
                     std::string_view what);

// [SECTION] writing
// Checks, before a long run, that write_file(path, …, inputs) would be allowed: a non-empty path
// in an existing, writable folder that is absent or a regular file, not a link and not one of
// inputs (a file owned by someone else is refused when its owner cannot be kept). Throws
// SessionError(path, "", "cannot write: …").
void check_output(const std::filesystem::path& path, const Inputs& inputs = {});

// One output written atomically: created by the constructor (after check_output's checks) as a
// temporary file ".NAME.tmp-XXXXXX" beside the target, filled by write() or through fd(), and put
// in place by commit(): fsync, the replaced file's mode and owner, the checks once more, rename,
// fsync of the folder. Destroyed uncommitted, it removes the temporary file and leaves the target
// as it was. A full disk is "cannot write NAME: No space left on device".
class AtomicFile {
 public:
  explicit AtomicFile(std::filesystem::path path, Inputs inputs = {});
  ~AtomicFile();
  AtomicFile(const AtomicFile&) = delete;
  AtomicFile& operator=(const AtomicFile&) = delete;

  void write(std::string_view bytes);
  // The temporary file's descriptor, e.g. for a child process to write into (as /dev/fd/N).
  [[nodiscard]] int fd() const { return fd_; }
  [[nodiscard]] const std::filesystem::path& temporary_path() const { return temporary_; }
  void commit();
  // Puts the file in place as `target`, a name in the same folder, only if nothing is there: the
  // temporary file is renamed with RENAME_NOREPLACE, so even a file that appeared at the name
  // since it was checked is never replaced. New files get rw-r--r--. Returns false, keeping the
  // written temporary file for another name, when the name is taken; throws SessionError on any
  // other failure (and discards the file).
  bool commit_new(const std::filesystem::path& target);

 private:
  void discard() noexcept;
  void close_for_commit(mode_t mode);

  std::filesystem::path path_;
  Inputs inputs_;
  std::filesystem::path temporary_;
  int fd_ = -1;
  bool committed_ = false;
};

// write_file(path, bytes) = AtomicFile(path, inputs), write(bytes), commit().
void write_file(const std::filesystem::path& path, std::string_view bytes,
                const Inputs& inputs = {});

// A new file, never over one: `first` (e.g. root/NAME.json), or beside it NAME-2.json,
// NAME-3.json, … up to NAME-<max_names>.json, whichever is free when the file is put in place
// (AtomicFile::commit_new: no race with a file appearing meanwhile). Returns the name it took;
// throws SessionError when all are taken ("… NAME-2 … are all taken") or the write fails.
std::filesystem::path write_new_file(const std::filesystem::path& first, std::string_view bytes,
                                     int max_names = 999);

// [SECTION] folders
// A folder of outputs (an animation's frames) replaced whole: the files are written into a new
// hidden folder ".NAME.tmp-XXXXXX" beside it; commit() puts it in place of the old folder, which
// must be absent, empty, or hold only files whose names `ours` accepts (an earlier run's
// frames), so no stale frame stays beside new ones and nothing else is ever deleted. Destroyed
// uncommitted, it removes the new folder.
class AtomicFolder {
 public:
  // Checks, before a long run, that the constructor and commit() would accept path.
  static void check(const std::filesystem::path& path, bool (*ours)(const std::string& name));

  AtomicFolder(std::filesystem::path path, bool (*ours)(const std::string& name));
  ~AtomicFolder();
  AtomicFolder(const AtomicFolder&) = delete;
  AtomicFolder& operator=(const AtomicFolder&) = delete;

  // Where the files go until commit().
  [[nodiscard]] const std::filesystem::path& temporary_path() const { return temporary_; }
  void commit();

 private:
  AtomicFolder() = default;
  void check_target() const;

  std::filesystem::path path_;
  bool (*ours_)(const std::string&) = nullptr;
  std::filesystem::path temporary_;
  bool committed_ = false;
};

// [SECTION] locks
// An exclusive advisory lock (flock) on an existing file, held while a run reads and rewrites it,
// so two `felis optimize` runs on one session cannot silently lose each other's iterations. A
// file locked by another process is refused at once with the holder's pid and command line. The
// lock is on the file the path named when it was taken (checked after locking, so a file replaced
// meanwhile is locked anew); a run that renames its result over it ends holding the old one.
class FileLock {
 public:
  // Locks path (which must exist) and returns its content read under the lock, at most
  // max_bytes (read_file's rules). Throws SessionError naming the holder when it is locked.
  FileLock(std::filesystem::path path, std::size_t max_bytes, std::string_view what);
  ~FileLock();
  FileLock(const FileLock&) = delete;
  FileLock& operator=(const FileLock&) = delete;

  [[nodiscard]] const ReadResult& content() const { return content_; }

 private:
  std::filesystem::path path_;
  int fd_ = -1;
  ReadResult content_;
};

}  // namespace felis::io
