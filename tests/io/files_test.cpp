// The safe writer, the capped reader, the frame folder and the session lock (felis/io/files.hpp):
// what each refuses, and that a refusal or a failure leaves every file as it was.
#include <fcntl.h>
#include <gtest/gtest.h>
#include <sys/file.h>
#include <sys/resource.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>

#include "felis/io/files.hpp"

namespace {

namespace fs = std::filesystem;
using felis::SessionError;
namespace io = felis::io;

std::string read_bytes(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  std::ostringstream buffer;
  buffer << in.rdbuf();
  return buffer.str();
}
void write_bytes(const fs::path& path, const std::string& bytes) {
  std::ofstream(path, std::ios::binary) << bytes;
}

// The message of the SessionError that f throws ("" when it throws none).
template <class F>
std::string error_of(F&& f) {
  try {
    f();
  } catch (const SessionError& e) {
    return e.what();
  }
  return "";
}

class Folder : public ::testing::Test {
 protected:
  void SetUp() override {
    std::string name = (fs::temp_directory_path() / "felis-io-XXXXXX").string();
    ASSERT_NE(::mkdtemp(name.data()), nullptr);
    dir = name;
  }
  void TearDown() override { fs::remove_all(dir); }
  // Every name in the folder (hidden temporary files included), sorted.
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir)) out.push_back(e.path().filename().string());
    std::sort(out.begin(), out.end());
    return out;
  }
  fs::path dir;
};

// [SECTION] reading
TEST_F(Folder, ReadsARegularFileAndRefusesOneOverTheCapBeforeReadingIt) {
  write_bytes(dir / "a.json", "0123456789");
  EXPECT_EQ(io::read_file(dir / "a.json", 10, "a session").text, "0123456789");
  EXPECT_EQ(io::read_file(dir / "a.json", 10, "a session").id, *io::file_id(dir / "a.json"));
  EXPECT_EQ(error_of([&] { io::read_file(dir / "a.json", 9, "a session"); }),
            (dir / "a.json").string() +
                ": cannot read: 10 bytes is larger than 9 bytes, the most a session may hold");
  // A sparse file of 65 MiB: refused from its size, without reading (or allocating) it.
  { std::ofstream(dir / "big.json"); }
  fs::resize_file(dir / "big.json", std::size_t{65} << 20);
  EXPECT_EQ(error_of([&] { io::read_file(dir / "big.json", io::kMaxSessionBytes, "a session"); }),
            (dir / "big.json").string() +
                ": cannot read: 65 MiB is larger than 64 MiB, the most a session may hold");
}

TEST(Read, ALongPathIsQuotedShort) {
  std::string path;
  for (int i = 0; i < 3000; ++i) path += "a/";
  path += "x.json";
  const std::string message = error_of([&] { io::read_file(path, 100, "a session"); });
  EXPECT_LT(message.size(), 300u) << message;
  EXPECT_EQ(message.rfind("a/a/", 0), 0u);
  EXPECT_NE(message.find("…: cannot read: "), std::string::npos) << message;
}

TEST(Read, RefusesDevicesAndFolders) {
  EXPECT_EQ(error_of([] { io::read_file("/dev/zero", io::kMaxSessionBytes, "a session"); }),
            "/dev/zero: cannot read: is a character device, not a session");
  EXPECT_EQ(error_of([] { io::read_file("/dev/urandom", io::kMaxSessionBytes, "a script"); }),
            "/dev/urandom: cannot read: is a character device, not a script");
  EXPECT_EQ(error_of([] { io::read_file("/", io::kMaxSessionBytes, "a session"); }),
            "/: cannot read: is a directory");
}

TEST_F(Folder, AFifoWithNoWriterReadsAsEmptyAndAStreamIsCapped) {
  const fs::path fifo = dir / "f.json";
  ASSERT_EQ(::mkfifo(fifo.c_str(), 0644), 0);
  EXPECT_EQ(io::read_file(fifo, 100, "a session").text, "");
  // A writer that sends more than the cap: refused once the cap is passed. (Opened read-write, the
  // descriptor is a writer that is there before the read starts; 12,000 bytes fit in the pipe.)
  const int writer = ::open(fifo.c_str(), O_RDWR);
  ASSERT_GE(writer, 0);
  const std::string bytes(12000, 'x');
  ASSERT_EQ(::write(writer, bytes.data(), bytes.size()), 12000);
  const std::string message = error_of([&] { io::read_file(fifo, 10000, "a script"); });
  ::close(writer);
  EXPECT_EQ(message,
            fifo.string() + ": cannot read: larger than 9 KiB, the most a script may hold");
}

// [SECTION] writing
TEST_F(Folder, WritesANewFileAndReplacesOneKeepingItsMode) {
  io::write_file(dir / "s.json", "one");
  EXPECT_EQ(read_bytes(dir / "s.json"), "one");
  EXPECT_EQ(fs::status(dir / "s.json").permissions(),
            fs::perms::owner_read | fs::perms::owner_write | fs::perms::group_read |
                fs::perms::others_read);
  fs::permissions(dir / "s.json", fs::perms::owner_read | fs::perms::owner_write);
  io::write_file(dir / "s.json", "two");
  EXPECT_EQ(read_bytes(dir / "s.json"), "two");
  EXPECT_EQ(fs::status(dir / "s.json").permissions(),
            fs::perms::owner_read | fs::perms::owner_write);
  EXPECT_EQ(names(), std::vector<std::string>{"s.json"});
}

// A new file never replaces one: the first free name of NAME.json, NAME-2.json, … is taken, also
// when a file appears at a name after the writer was made (the race a check-then-rename had), and
// a link at a name is never followed; all names taken is an error that leaves nothing behind.
TEST_F(Folder, ANewFileTakesTheFirstFreeNameAndNeverReplacesOne) {
  write_bytes(dir / "s.json", "theirs");
  EXPECT_EQ(io::write_new_file(dir / "s.json", "mine"), dir / "s-2.json");
  EXPECT_EQ(read_bytes(dir / "s.json"), "theirs");
  EXPECT_EQ(read_bytes(dir / "s-2.json"), "mine");
  ASSERT_EQ(::symlink("elsewhere", (dir / "s-3.json").c_str()), 0);
  EXPECT_EQ(io::write_new_file(dir / "s.json", "again"), dir / "s-4.json");
  EXPECT_EQ(fs::read_symlink(dir / "s-3.json"), "elsewhere");
  EXPECT_EQ(read_bytes(dir / "s-4.json"), "again");

  io::AtomicFile late(dir / "late.json");
  late.write("mine");
  write_bytes(dir / "late.json", "appeared meanwhile");
  EXPECT_FALSE(late.commit_new(dir / "late.json"));
  EXPECT_EQ(read_bytes(dir / "late.json"), "appeared meanwhile");
  EXPECT_TRUE(late.commit_new(dir / "late-2.json"));
  EXPECT_EQ(read_bytes(dir / "late-2.json"), "mine");

  const std::string full = error_of([&] { (void)io::write_new_file(dir / "s.json", "x", 3); });
  EXPECT_NE(full.find("s-2.json … s-3.json beside it are all taken"), std::string::npos) << full;
  EXPECT_EQ(names(), (std::vector<std::string>{"late-2.json", "late.json", "s-2.json", "s-3.json",
                                               "s-4.json", "s.json"}));
}

TEST_F(Folder, KeepsTheOwnerOfAReplacedFile) {
  if (::geteuid() != 0) GTEST_SKIP() << "changing a file's owner needs root";
  io::write_file(dir / "s.json", "one");
  ASSERT_EQ(::chown((dir / "s.json").c_str(), 65534, 65534), 0);
  io::write_file(dir / "s.json", "two");
  struct stat st {};
  ASSERT_EQ(::stat((dir / "s.json").c_str(), &st), 0);
  EXPECT_EQ(st.st_uid, 65534u);
  EXPECT_EQ(st.st_gid, 65534u);
}

TEST_F(Folder, RefusesLinksFifosDevicesFoldersAndItsInputsLeavingThemAsTheyWere) {
  write_bytes(dir / "real.json", "real");
  fs::create_symlink("real.json", dir / "link.json");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0644), 0);
  fs::create_directory(dir / "folder");
  const auto before = names();
  EXPECT_EQ(error_of([&] { io::write_file(dir / "link.json", "new"); }),
            (dir / "link.json").string() +
                ": cannot write: is a symbolic link (to real.json); felis replaces files, not "
                "links: write to the file itself");
  EXPECT_TRUE(fs::is_symlink(dir / "link.json"));
  EXPECT_EQ(read_bytes(dir / "real.json"), "real");
  // A FIFO is refused without opening it (opening one with no reader would block).
  EXPECT_EQ(error_of([&] { io::write_file(dir / "fifo", "new"); }),
            (dir / "fifo").string() + ": cannot write: is a FIFO; felis writes only regular files");
  EXPECT_TRUE(fs::is_fifo(dir / "fifo"));
  EXPECT_EQ(error_of([&] { io::write_file("/dev/null", "new"); }),
            "/dev/null: cannot write: is a character device; felis writes only regular files");
  EXPECT_TRUE(fs::is_character_file("/dev/null"));
  EXPECT_EQ(error_of([&] { io::write_file(dir / "folder", "new"); }),
            (dir / "folder").string() + ": cannot write: is a directory");
  EXPECT_EQ(error_of([&] { io::write_file("", "new"); }), "cannot write: no file name given");
  const io::Inputs inputs = {*io::file_id(dir / "real.json")};
  // Named directly or through another path, the input is not replaced.
  EXPECT_EQ(error_of([&] { io::write_file(dir / "real.json", "new", inputs); }),
            (dir / "real.json").string() +
                ": cannot write: is this command's input; choose another name");
  EXPECT_NE(error_of([&] { io::write_file(dir / "folder/../real.json", "new", inputs); }), "");
  EXPECT_EQ(read_bytes(dir / "real.json"), "real");
  EXPECT_EQ(names(), before) << "a refused write left a file behind";
}

TEST_F(Folder, ALinkPlantedAtATemporaryNameIsNeverFollowed) {
  // The old PNG writer's predictable temporary name for out.png in this process.
  write_bytes(dir / "victim", "victim");
  fs::create_symlink(dir / "victim", dir / (".out.png.tmp" + std::to_string(::getpid()) + ".png"));
  for (int i = 0; i < 8; ++i) {
    fs::create_symlink(dir / "victim", dir / (".out.png.tmp-planted" + std::to_string(i)));
  }
  io::write_file(dir / "out.png", "picture");
  EXPECT_EQ(read_bytes(dir / "victim"), "victim");
  EXPECT_EQ(read_bytes(dir / "out.png"), "picture");
}

TEST_F(Folder, AnUncommittedFileLeavesTheTargetAndNoTemporaryFile) {
  write_bytes(dir / "s.json", "old");
  {
    io::AtomicFile file(dir / "s.json");
    file.write("half of the new");
    EXPECT_TRUE(fs::exists(file.temporary_path()));
  }
  EXPECT_EQ(read_bytes(dir / "s.json"), "old");
  EXPECT_EQ(names(), std::vector<std::string>{"s.json"});
}

TEST_F(Folder, AFailedWriteIsAnErrorAndKeepsTheOldFile) {
  write_bytes(dir / "s.json", "old");
  // A file-size limit makes write(2) fail as a full disk would (EFBIG instead of ENOSPC); in a
  // child, so the limit stays there.
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    std::signal(SIGXFSZ, SIG_IGN);
    const rlimit limit{1000, 1000};
    ::setrlimit(RLIMIT_FSIZE, &limit);
    const std::string message =
        error_of([&] { io::write_file(dir / "s.json", std::string(5000, 'n')); });
    ::_exit(message == (dir / "s.json").string() + ": cannot write: File too large" ? 0 : 1);
  }
  int status = 0;
  ASSERT_EQ(::waitpid(child, &status, 0), child);
  EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0);
  EXPECT_EQ(read_bytes(dir / "s.json"), "old");
  EXPECT_EQ(names(), std::vector<std::string>{"s.json"});
}

TEST_F(Folder, ChecksAFileThatBecameALinkDuringTheRunAgainAtCommit) {
  write_bytes(dir / "s.json", "old");
  write_bytes(dir / "other", "other");
  io::AtomicFile file(dir / "s.json");
  file.write("new");
  fs::remove(dir / "s.json");
  fs::create_symlink("other", dir / "s.json");
  EXPECT_NE(error_of([&] { file.commit(); }), "");
  EXPECT_TRUE(fs::is_symlink(dir / "s.json"));
  EXPECT_EQ(read_bytes(dir / "other"), "other");
}

// [SECTION] folders
bool frame_name(const std::string& name) {
  return name.rfind("frame_", 0) == 0;
}

TEST_F(Folder, AFrameFolderIsReplacedWholeAndAForeignFolderIsRefused) {
  fs::create_directory(dir / "frames");
  for (int i = 0; i < 5; ++i) write_bytes(dir / "frames" / ("frame_" + std::to_string(i)), "old");
  {
    io::AtomicFolder folder(dir / "frames", &frame_name);
    for (int i = 0; i < 2; ++i) {
      io::write_file(folder.temporary_path() / ("frame_" + std::to_string(i)), "new");
    }
    folder.commit();
  }
  std::vector<std::string> frames;
  for (const auto& e : fs::directory_iterator(dir / "frames")) {
    frames.push_back(e.path().filename().string());
    EXPECT_EQ(read_bytes(e.path()), "new");
  }
  std::sort(frames.begin(), frames.end());
  EXPECT_EQ(frames, (std::vector<std::string>{"frame_0", "frame_1"})) << "stale frames stayed";
  EXPECT_EQ(names(), std::vector<std::string>{"frames"});

  write_bytes(dir / "frames" / "notes.txt", "mine");
  EXPECT_EQ(error_of([&] { io::AtomicFolder(dir / "frames", &frame_name); }),
            (dir / "frames").string() +
                ": cannot write frames: the folder holds \"notes.txt\", which is not a frame of an "
                "earlier run; give an empty or new folder");
  EXPECT_EQ(read_bytes(dir / "frames" / "notes.txt"), "mine");
  // Abandoned: nothing left beside it.
  { io::AtomicFolder folder(dir / "new-frames", &frame_name); }
  EXPECT_EQ(names(), std::vector<std::string>{"frames"});
}

// [SECTION] locks
TEST_F(Folder, ALockedSessionIsRefusedNamingItsHolder) {
  write_bytes(dir / "s.json", "session");
  int ready[2];
  int release[2];
  ASSERT_EQ(::pipe(ready), 0);
  ASSERT_EQ(::pipe(release), 0);
  const pid_t child = ::fork();
  ASSERT_GE(child, 0);
  if (child == 0) {
    const io::FileLock lock(dir / "s.json", 100, "a session");
    char c = lock.content().text == "session" ? 'y' : 'n';
    (void)!::write(ready[1], &c, 1);
    (void)!::read(release[0], &c, 1);
    ::_exit(0);
  }
  char c = 0;
  ASSERT_EQ(::read(ready[0], &c, 1), 1);
  EXPECT_EQ(c, 'y');
  const std::string message = error_of([&] { io::FileLock(dir / "s.json", 100, "a session"); });
  EXPECT_NE(message.find(": is being optimised by process " + std::to_string(child)),
            std::string::npos)
      << message;
  EXPECT_NE(message.find("wait for it to finish, or write elsewhere with -o"), std::string::npos);
  (void)!::write(release[1], &c, 1);
  int status = 0;
  ::waitpid(child, &status, 0);
  // Released with its holder.
  EXPECT_EQ(io::FileLock(dir / "s.json", 100, "a session").content().text, "session");
}

TEST_F(Folder, ALockFollowsAFileReplacedByRename) {
  write_bytes(dir / "s.json", "one");
  const io::FileLock first(dir / "s.json", 100, "a session");
  io::write_file(dir / "s.json", "two");
  // The new file is another inode: not locked by `first`, read as it is now.
  EXPECT_EQ(io::FileLock(dir / "s.json", 100, "a session").content().text, "two");
}

}  // namespace
