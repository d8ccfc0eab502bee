// Autosave and recovery (docs/recovery.md): a document's unsaved work is kept in a recovery file
// beside its session (NAME.recovery.json) every few seconds and at each run's end, offered when
// that session is next opened, and removed when it is saved or its changes are discarded. A
// recovery file is a session as Save writes it, with a "recovery" object in its "ui" block that
// says what it recovers, so `felis validate` and `felis gui` read it as any session.
//
// [SECTION] settings   [SECTION] files and processes   [SECTION] the header   [SECTION] finding
// [SECTION] the workbench's state
#pragma once

#include <array>
#include <chrono>
#include <cstdint>
#include <deque>
#include <filesystem>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "felis/session/session.hpp"
#include "felis/workbench/out_dir.hpp"

namespace felis::workbench {

// [SECTION] settings
// Unsaved changes reach their recovery file at most this long after they were made (and at once
// when a run ends). Writing is skipped while nothing changed since the last autosave.
inline constexpr std::chrono::seconds kAutosaveInterval{5};

struct RecoveryOptions {
  bool enabled = false;  // the window and `felis serve`; a script's run is not autosaved
  // Where the recoveries of sessions with no file yet go (new from a preset, opened from a PNG),
  // and of sessions whose own folder cannot take one: default_recovery_folder() for the window,
  // --root for `felis serve`; "" keeps none.
  std::filesystem::path folder;
  std::chrono::steady_clock::duration interval = kAutosaveInterval;
  // The clock frame() ticks with (tests give a fake one); steady_clock::now when empty.
  std::function<std::chrono::steady_clock::time_point()> clock;
};

// $XDG_STATE_HOME/felis/recovery, or ~/.local/state/felis/recovery; "" without either variable.
std::filesystem::path default_recovery_folder();

// [SECTION] files and processes
// A file's size and modification time: whether a session file changed since it was opened.
struct FileStamp {
  std::uintmax_t size = 0;
  std::int64_t mtime_ns = 0;
  friend bool operator==(const FileStamp&, const FileStamp&) = default;
};
std::optional<FileStamp> file_stamp(const std::filesystem::path& path);

// The process that writes a recovery file. A file whose writer still runs belongs to that felis
// (another window or server editing the same session): it is neither offered nor touched.
struct ProcessMark {
  int pid = 0;
  std::uint64_t started = 0;  // its start time (clock ticks after boot): a reused pid differs
  std::string host;
  friend bool operator==(const ProcessMark&, const ProcessMark&) = default;
};
ProcessMark this_process();
// True when mark names a process of this host other than this one that runs now.
bool runs_elsewhere(const ProcessMark& mark);

// "2025-03-12 14:32:05", local time.
std::string local_time_text(std::int64_t unix_seconds);

// [SECTION] the header
// What a recovery file says about itself: the "recovery" object of its session's ui block.
struct RecoveryHeader {
  std::filesystem::path of;           // the session file it recovers (absolute); "" unsaved
  std::optional<FileStamp> original;  // that file when its editing began (nullopt: no file)
  std::int64_t saved_ms = 0;          // when it was written (ms since 1970)
  ProcessMark writer;
};
void put_recovery_header(Session& session, const RecoveryHeader& header);
// Takes the header out of the session's ui block (a session carries one only in its recovery
// file): nullopt when it has none. Throws SessionError at its JSON path (/ui/recovery/…) when it
// is malformed; the ui block has lost it all the same.
std::optional<RecoveryHeader> take_recovery_header(Session& session,
                                                   const std::string& source_name);

// STEM.recovery.json beside the session file DIR/STEM.EXT.
std::filesystem::path recovery_beside(const std::filesystem::path& session);
// Whether a file name is one a recovery file takes: STEM.recovery.json or STEM.recovery-N.json
// (the names io::write_new_file tries), for this stem or (stem empty) any.
bool is_recovery_name(const std::string& file_name, const std::string& stem = {});

// [SECTION] finding
// A recovery file found for a session, to offer.
struct Recovery {
  std::filesystem::path file;
  Session session;  // what it holds, its run included, the header taken out
  RecoveryHeader header;
  std::string stale;  // how its session file changed since the recovered editing began ("": not)
};

struct RecoveryLookup {
  std::vector<Recovery> offers;    // newest first
  std::vector<std::string> notes;  // files kept aside (damaged) or left to the felis writing them
};

// The recoveries of the session file `session`: STEM.recovery*.json beside it, and those in
// `folder` whose header names it. With session empty: those in folder of sessions with no file.
// A recovery file that is not a valid session, or whose header is malformed, is copied aside as
// STEM.recovery-damaged.json (never over a file) and removed, and a note names it and says why;
// a file of that name that carries no header (a session someone named so) is left alone. While
// confined, files outside the folder are not read.
RecoveryLookup find_recoveries(const std::filesystem::path& session,
                               const std::filesystem::path& folder, const OutDir& confined);

// The recovery files in a folder (the per-user one: Open lists them), newest first.
std::vector<std::filesystem::path> recovery_files_in(const std::filesystem::path& folder);

// [SECTION] the workbench's state
// What the workbench keeps for autosave and recovery (recovery.cpp implements its methods).
struct AutosaveState {
  // What the last autosave held: the document's revision, the live knots and the run's snapshot.
  struct Key {
    std::uint64_t revision = 0;
    std::array<std::vector<double>, kInputDim> knots;
    const void* snapshot = nullptr;
    friend bool operator==(const Key&, const Key&) = default;
  };
  std::filesystem::path slot;         // the recovery file this document writes ("" none yet)
  std::optional<FileStamp> original;  // the document's file when it was opened or last saved
  bool started = false;               // the first tick has been
  bool lookup = false;                // look for the document's recoveries at the next tick
  std::optional<Key> written;
  std::optional<std::chrono::steady_clock::time_point> changed_at;  // first seen, not written
  // The run as the last tick saw it: a run that ended since is written at once (also one that
  // started and ended between two ticks: a command done since, not a load).
  bool was_running = false;
  std::uint64_t commands_done = 0;
  bool failure_told = false;  // a failed autosave says so once
  std::deque<Recovery> offers;
  std::chrono::steady_clock::time_point last_tick{};
};

}  // namespace felis::workbench
