// Autosave and recovery (recovery.hpp, docs/recovery.md): the recovery file's name, header and
// writer, finding a session's recoveries, and the workbench's side — the tick that autosaves, the
// removal on save or discard, and the "Recovered changes" prompt's answers.
//
// [SECTION] files and processes   [SECTION] the header   [SECTION] finding   [SECTION] the
// workbench: tick and autosave   [SECTION] the workbench: offers
#include "felis/workbench/recovery.hpp"

#include <signal.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <climits>
#include <cstdlib>
#include <ctime>
#include <fstream>
#include <functional>
#include <iterator>
#include <sstream>
#include <system_error>
#include <utility>

#include "felis/io/files.hpp"
#include "felis/session/files.hpp"
#include "felis/session/format.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

namespace fs = std::filesystem;

// [SECTION] files and processes

fs::path default_recovery_folder() {
  if (const char* state = std::getenv("XDG_STATE_HOME"); state != nullptr && *state != '\0') {
    return fs::path(state) / "felis" / "recovery";
  }
  if (const char* home = std::getenv("HOME"); home != nullptr && *home != '\0') {
    return fs::path(home) / ".local" / "state" / "felis" / "recovery";
  }
  return {};
}

std::optional<FileStamp> file_stamp(const fs::path& path) {
  struct stat st {};
  if (path.empty() || ::stat(path.c_str(), &st) != 0) return std::nullopt;
  return FileStamp{static_cast<std::uintmax_t>(st.st_size),
                   static_cast<std::int64_t>(st.st_mtim.tv_sec) * 1'000'000'000 +
                       static_cast<std::int64_t>(st.st_mtim.tv_nsec)};
}

namespace {

// A process's start time, field 22 of /proc/PID/stat (0 when it cannot be read). The command
// name before it is in parentheses and may hold spaces: the fields are counted after the last ')'.
std::uint64_t process_start(int pid) {
  std::ifstream in("/proc/" + std::to_string(pid) + "/stat");
  std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
  const std::size_t paren = text.rfind(')');
  if (paren == std::string::npos) return 0;
  std::istringstream fields(text.substr(paren + 1));
  std::string field;
  for (int k = 3; k <= 22 && fields >> field; ++k) {
    if (k == 22) return std::strtoull(field.c_str(), nullptr, 10);
  }
  return 0;
}

std::string host_name() {
  char name[HOST_NAME_MAX + 1] = {};
  if (::gethostname(name, sizeof name - 1) != 0) return {};
  return name;
}

}  // namespace

ProcessMark this_process() {
  const int pid = static_cast<int>(::getpid());
  return ProcessMark{pid, process_start(pid), host_name()};
}

bool runs_elsewhere(const ProcessMark& mark) {
  if (mark.pid <= 0 || mark.host != host_name()) return false;  // another host's: cannot tell
  if (mark.pid == static_cast<int>(::getpid())) return false;
  if (::kill(mark.pid, 0) != 0 && errno != EPERM) return false;
  // A pid taken again by another process since is not the writer.
  return mark.started == 0 || process_start(mark.pid) == mark.started;
}

std::string local_time_text(std::int64_t unix_seconds) {
  const std::time_t t = static_cast<std::time_t>(unix_seconds);
  std::tm local{};
  ::localtime_r(&t, &local);
  char text[32];
  std::strftime(text, sizeof text, "%Y-%m-%d %H:%M:%S", &local);
  return text;
}

// [SECTION] the header

void put_recovery_header(Session& session, const RecoveryHeader& header) {
  Json ui = session_ui(session);
  if (!ui.is_object()) ui = Json::object();
  Json h = Json::object();
  h["of"] = header.of.string();
  if (header.original) {
    h["file"] = {{"size", header.original->size}, {"mtime_ns", header.original->mtime_ns}};
  } else {
    h["file"] = nullptr;
  }
  h["saved"] = local_time_text(header.saved_ms / 1000);  // for people; saved_ms is what counts
  h["saved_ms"] = header.saved_ms;
  h["writer"] = {
      {"pid", header.writer.pid}, {"started", header.writer.started}, {"host", header.writer.host}};
  ui["recovery"] = std::move(h);
  set_session_ui(session, ui);
}

std::optional<RecoveryHeader> take_recovery_header(Session& session,
                                                   const std::string& source_name) {
  Json ui = session_ui(session);
  if (!ui.is_object() || !ui.contains("recovery")) return std::nullopt;
  const Json h = ui["recovery"];
  ui.erase("recovery");
  session.ui = ui.empty() ? std::string() : ui.dump();
  const auto fail = [&](const std::string& key, const std::string& what) {
    throw SessionError(source_name, "/ui/recovery" + (key.empty() ? "" : "/" + key), what);
  };
  if (!h.is_object()) fail("", "expected an object (what the recovery file recovers)");
  const auto integer = [&](const Json& parent, const std::string& key, const std::string& where) {
    if (!parent.contains(key) || !parent[key].is_number_integer()) {
      fail(where.empty() ? key : where + "/" + key, "expected an integer");
    }
    return parent[key].get<std::int64_t>();
  };
  RecoveryHeader header;
  if (!h.contains("of") || !h["of"].is_string()) fail("of", "expected the session's path");
  header.of = h["of"].get<std::string>();
  if (h.contains("file") && !h["file"].is_null()) {
    if (!h["file"].is_object()) fail("file", "expected an object or null");
    const std::int64_t size = integer(h["file"], "size", "file");
    if (size < 0) fail("file/size", "expected a size, got " + std::to_string(size));
    header.original =
        FileStamp{static_cast<std::uintmax_t>(size), integer(h["file"], "mtime_ns", "file")};
  }
  header.saved_ms = integer(h, "saved_ms", "");
  if (!h.contains("writer") || !h["writer"].is_object()) fail("writer", "expected an object");
  const Json& w = h["writer"];
  header.writer.pid =
      static_cast<int>(std::clamp<std::int64_t>(integer(w, "pid", "writer"), 0, INT_MAX));
  header.writer.started =
      static_cast<std::uint64_t>(std::max<std::int64_t>(integer(w, "started", "writer"), 0));
  if (!w.contains("host") || !w["host"].is_string()) fail("writer/host", "expected a string");
  header.writer.host = w["host"].get<std::string>();
  return header;
}

fs::path recovery_beside(const fs::path& session) {
  return session.parent_path() / (session.stem().string() + ".recovery.json");
}

bool is_recovery_name(const std::string& file_name, const std::string& stem) {
  static const std::string kMark = ".recovery";
  static const std::string kJson = ".json";
  if (file_name.size() < kMark.size() + kJson.size() || !file_name.ends_with(kJson)) return false;
  const std::string base = file_name.substr(0, file_name.size() - kJson.size());
  // STEM.recovery, or STEM.recovery-N
  std::size_t mark = base.rfind(kMark);
  if (mark == std::string::npos || mark == 0) return false;
  const std::string rest = base.substr(mark + kMark.size());
  if (!rest.empty()) {
    if (rest.size() < 2 || rest[0] != '-' ||
        !std::all_of(rest.begin() + 1, rest.end(), [](char c) { return c >= '0' && c <= '9'; })) {
      return false;
    }
  }
  return stem.empty() || base.substr(0, mark) == stem;
}

// [SECTION] finding

namespace {

// A damaged recovery file copied aside (through the safe writer, never over a file) and removed
// from the names that are looked at; the note says what and why.
std::string keep_aside(const fs::path& file, const std::string& why, const OutDir& confined) {
  const std::string name = file.filename().string();
  const fs::path aside =
      file.parent_path() / (name.substr(0, name.size() - 5) + "-damaged.json");  // - ".json"
  try {
    if (std::string outside = confined.outside(aside); !outside.empty()) {
      throw SessionError("", "", outside);
    }
    const io::ReadResult bytes = io::read_file(file, io::kMaxSessionBytes, "a recovery file");
    const fs::path kept = io::write_new_file(aside, bytes.text);
    std::error_code ec;
    fs::remove(file, ec);
    return name + " is not a recovery file Felis can read (" + why + "): kept aside as " +
           kept.filename().string();
  } catch (const SessionError& e) {
    return name + " is not a recovery file Felis can read (" + why +
           "), and could not be kept aside (" + e.what() + "): left where it is";
  }
}

// How the session file changed since its recovered editing began ("" when it did not).
std::string staleness(const fs::path& session, const RecoveryHeader& header) {
  if (session.empty()) return {};
  const std::string name = session.filename().string();
  const std::optional<FileStamp> now = file_stamp(session);
  if (now == header.original) return {};
  if (!now) return name + " no longer exists: Save writes it again";
  const std::int64_t seconds = now->mtime_ns / 1'000'000'000;
  if (!header.original) {
    return name + " was made (" + local_time_text(seconds) +
           ") after these changes began: Restore, then Save, replaces it";
  }
  return name + " was changed (" + local_time_text(seconds) +
         ") after these changes began: Restore, then Save, replaces that version";
}

}  // namespace

RecoveryLookup find_recoveries(const fs::path& session, const fs::path& folder,
                               const OutDir& confined) {
  RecoveryLookup found;
  const fs::path session_folder =
      session.empty() ? fs::path() : (session.has_parent_path() ? session.parent_path() : ".");
  const std::string stem = session.stem().string();
  std::error_code ec;
  const fs::path session_resolved = session.empty() ? fs::path() : OutDir::resolved(session);
  // (file, beside): the names to look at, beside the session first.
  std::vector<std::pair<fs::path, bool>> candidates;
  const auto list = [&](const fs::path& dir, bool beside) {
    if (dir.empty()) return;
    for (auto it = fs::directory_iterator(dir, ec); !ec && it != fs::directory_iterator();
         it.increment(ec)) {
      const std::string name = it->path().filename().string();
      if (!is_recovery_name(name, beside ? stem : std::string())) continue;
      // Felis writes them as regular files: a link of that name is not followed.
      if (!fs::is_regular_file(it->symlink_status(ec))) continue;
      if (confined.confined() && !confined.outside(it->path()).empty()) continue;
      candidates.emplace_back(it->path(), beside);
    }
    ec.clear();
  };
  list(session_folder, true);
  if (!folder.empty() &&
      (session_folder.empty() || OutDir::resolved(folder) != OutDir::resolved(session_folder))) {
    list(folder, false);
  }
  for (const auto& [file, beside] : candidates) {
    Session recovered;
    std::optional<RecoveryHeader> header;
    try {
      recovered = load_session(file);
      header = take_recovery_header(recovered, file.filename().string());
    } catch (const SessionError& e) {
      found.notes.push_back(keep_aside(file, e.what(), confined));
      continue;
    }
    if (!header) continue;  // a session named so by someone: not ours
    // Whose it is: beside, the session of that name; in the folder, the one its path names.
    if (session.empty()) {
      if (!header->of.empty()) continue;
    } else if (beside) {
      if (header->of.filename() != session.filename()) continue;
    } else if (header->of.empty() || OutDir::resolved(header->of) != session_resolved) {
      continue;
    }
    if (runs_elsewhere(header->writer)) {
      found.notes.push_back(file.filename().string() + " belongs to felis process " +
                            std::to_string(header->writer.pid) +
                            ", which still runs: it is left to it");
      continue;
    }
    Recovery r;
    r.file = file;
    r.stale = staleness(session, *header);
    r.header = std::move(*header);
    r.session = std::move(recovered);
    found.offers.push_back(std::move(r));
  }
  // Newest first; two written in one millisecond by their files' times.
  const auto written = [](const Recovery& r) {
    const std::optional<FileStamp> stamp = file_stamp(r.file);
    return std::make_pair(r.header.saved_ms, stamp ? stamp->mtime_ns : 0);
  };
  std::stable_sort(found.offers.begin(), found.offers.end(),
                   [&](const Recovery& a, const Recovery& b) { return written(a) > written(b); });
  return found;
}

std::vector<fs::path> recovery_files_in(const fs::path& folder) {
  std::vector<std::pair<std::int64_t, fs::path>> found;
  std::error_code ec;
  for (auto it = fs::directory_iterator(folder, ec);
       !folder.empty() && !ec && it != fs::directory_iterator(); it.increment(ec)) {
    if (!is_recovery_name(it->path().filename().string()) ||
        !fs::is_regular_file(it->symlink_status(ec))) {
      continue;
    }
    const std::optional<FileStamp> stamp = file_stamp(it->path());
    found.emplace_back(stamp ? stamp->mtime_ns : 0, it->path());
  }
  std::sort(found.begin(), found.end(), std::greater<>());
  std::vector<fs::path> files;
  for (auto& [time, file] : found) files.push_back(std::move(file));
  return files;
}

// [SECTION] the workbench: tick and autosave

void Workbench::tick(std::chrono::steady_clock::time_point now) {
  const RecoveryOptions& options = options_.recovery;
  if (!options.enabled) return;
  AutosaveState& a = autosave_;
  a.last_tick = now;
  if (!a.started) {
    a.started = true;
    // At the start with no session: the recoveries of sessions that had no file.
    if (document_.path().empty() && !options.folder.empty()) a.lookup = true;
  }
  if (a.lookup) {
    a.lookup = false;
    look_for_recoveries();
  }
  const bool run_ended = run_ended_since_tick();
  a.was_running = snapshot_->running;
  a.commands_done = snapshot_->commands_done;
  if (!modified()) {
    // Saved, discarded, or undone back to the file: nothing to recover.
    if (!a.slot.empty()) drop_recovery_file();
    a.changed_at.reset();
    return;
  }
  const AutosaveState::Key key = autosave_key();
  if (a.written == key) {
    a.changed_at.reset();
    return;
  }
  if (!a.changed_at) a.changed_at = now;
  if (!run_ended && now - *a.changed_at < options.interval) return;
  if (const std::string failure = write_recovery(key); failure.empty()) {
    if (a.failure_told) status_ = "autosaved again: unsaved changes are kept in " + a.slot.string();
    a.failure_told = false;
  } else {
    a.changed_at = now;  // tried again after another interval, said once
    if (!a.failure_told) {
      status_ = "could not autosave: " + failure +
                " (the unsaved changes are only in this window: save them)";
    }
    a.failure_told = true;
  }
}

std::optional<std::chrono::steady_clock::time_point> Workbench::next_deadline() const {
  const AutosaveState& a = autosave_;
  if (!options_.recovery.enabled) return std::nullopt;
  if (!a.started || a.lookup) return std::chrono::steady_clock::time_point{};
  if (!modified()) {
    if (!a.slot.empty()) return std::chrono::steady_clock::time_point{};  // to remove it
    return std::nullopt;
  }
  if (a.written == autosave_key()) return std::nullopt;
  if (run_ended_since_tick()) return std::chrono::steady_clock::time_point{};
  // A change made after the last tick (in the frame that ended with it) is seen by the next one.
  return (a.changed_at ? *a.changed_at : a.last_tick) + options_.recovery.interval;
}

bool Workbench::run_ended_since_tick() const {
  const RunSnapshot& run = *snapshot_;
  if (run.running) return false;
  return autosave_.was_running ||
         (run.commands_done != autosave_.commands_done && run.commands_done > ignore_best_until_);
}

AutosaveState::Key Workbench::autosave_key() const {
  return AutosaveState::Key{document_.revision(), document_.session().controls.coefficients,
                            snapshot_.get()};
}

fs::path Workbench::autosave_now() {
  if (!modified()) return {};
  const AutosaveState::Key key = autosave_key();
  if (autosave_.written != key || autosave_.slot.empty()) {
    if (std::string failure = write_recovery(key); !failure.empty()) {
      throw SessionError("", "", failure);
    }
  }
  return autosave_.slot;
}

std::string Workbench::write_recovery(const AutosaveState::Key& key) {
  AutosaveState& a = autosave_;
  try {
    Session session = session_with_run();
    RecoveryHeader header;
    std::error_code ec;
    if (!document_.path().empty())
      header.of = fs::absolute(document_.path(), ec).lexically_normal();
    header.original = a.original;
    header.saved_ms = std::chrono::duration_cast<std::chrono::milliseconds>(
                          std::chrono::system_clock::now().time_since_epoch())
                          .count();
    header.writer = this_process();
    put_recovery_header(session, header);
    // The slot stays this document's while it lies where writes may go (a recovery file opened
    // by `felis serve` before it was confined may not).
    if (!a.slot.empty() && !out_.outside(a.slot).empty()) a.slot.clear();
    if (a.slot.empty()) {
      a.slot = new_recovery_file(session);
    } else {
      save_session_atomic(session, a.slot);
    }
    a.written = key;
    a.changed_at.reset();
    return {};
  } catch (const std::exception& e) {
    return e.what();
  }
}

fs::path Workbench::new_recovery_file(const Session& session) const {
  // A new name, never over a file: STEM.recovery.json beside the session, or STEM.recovery-2.json
  // … when that one is taken (a recovery kept for later, another felis's, a user's own file).
  std::string beside_failure;
  if (!document_.path().empty()) {
    const fs::path first = recovery_beside(document_.path());
    try {
      if (std::string why = out_.outside(first); !why.empty()) throw SessionError("", "", why);
      return save_new_session(session, first);
    } catch (const SessionError& e) {
      beside_failure = e.what();
    }
  }
  const fs::path& folder = options_.recovery.folder;
  if (folder.empty()) {
    throw SessionError("", "",
                       beside_failure.empty()
                           ? "an unsaved session has no recovery folder ($XDG_STATE_HOME or $HOME)"
                           : beside_failure);
  }
  // The folder: unsaved-TIME.recovery.json, or STEM-TIME.recovery.json for a session whose own
  // folder could not take it.
  const std::time_t now = std::time(nullptr);
  std::tm local{};
  ::localtime_r(&now, &local);
  char stamp[32];
  std::strftime(stamp, sizeof stamp, "%Y%m%d-%H%M%S", &local);
  const std::string stem = document_.path().empty() ? "unsaved" : document_.path().stem().string();
  const fs::path first = folder / (stem + "-" + stamp + ".recovery.json");
  try {
    if (std::string why = out_.outside(first); !why.empty()) throw SessionError("", "", why);
    std::error_code ec;
    fs::create_directories(folder, ec);
    if (ec) throw SessionError(folder.string(), "", "cannot make the folder: " + ec.message());
    return save_new_session(session, first);
  } catch (const SessionError& e) {
    throw SessionError(
        "", "",
        beside_failure.empty() ? std::string(e.what()) : beside_failure + "; and " + e.what());
  }
}

void Workbench::drop_recovery_file() {
  AutosaveState& a = autosave_;
  if (!a.slot.empty()) {
    std::error_code ec;
    if (fs::is_regular_file(fs::symlink_status(a.slot, ec)) && !fs::remove(a.slot, ec) && ec) {
      status_ +=
          " (could not remove the recovery file " + a.slot.string() + ": " + ec.message() + ")";
    }
  }
  a.slot.clear();
  a.written.reset();
  a.changed_at.reset();
}

// [SECTION] the workbench: offers

std::optional<fs::path> Workbench::opened_for_recovery(Session& session, const fs::path& path) {
  AutosaveState& a = autosave_;
  a.offers.clear();
  a.slot.clear();
  a.written.reset();
  a.changed_at.reset();
  a.original.reset();
  a.lookup = false;
  std::optional<RecoveryHeader> header;
  try {
    // Always taken out: a header saved into another file would make it look like a recovery.
    header = take_recovery_header(session, path.filename().string());
  } catch (const SessionError& e) {
    status_ = std::string("the recovery header was ignored: ") + e.what();
  }
  if (!header || !options_.recovery.enabled) {
    a.lookup = options_.recovery.enabled && !path.empty();
    return std::nullopt;
  }
  // A recovery file opened (Restore, or given by name): its session's changes, unsaved. Its file
  // becomes this document's recovery file unless another felis still writes it.
  fs::path of = header->of;
  if (!of.empty() && of.is_relative()) of = path.parent_path() / of;
  if (!runs_elsewhere(header->writer)) a.slot = path;
  a.original = header->original;
  return of;
}

void Workbench::look_for_recoveries() {
  AutosaveState& a = autosave_;
  a.original = file_stamp(document_.path());
  RecoveryLookup found = find_recoveries(document_.path(), options_.recovery.folder, out_);
  a.offers.assign(std::make_move_iterator(found.offers.begin()),
                  std::make_move_iterator(found.offers.end()));
  std::string notes;
  for (const std::string& note : found.notes) notes += (notes.empty() ? "" : "; ") + note;
  if (!notes.empty()) status_ = notes;
  if (!a.offers.empty()) files_.ask_recovery();
}

void Workbench::restore_recovery() {
  if (autosave_.offers.empty()) return;
  Recovery offer = std::move(autosave_.offers.front());
  autosave_.offers.clear();
  Session session = std::move(offer.session);
  put_recovery_header(session, offer.header);  // open() takes it as a recovery file's
  const std::string when = local_time_text(offer.header.saved_ms / 1000);
  open(std::move(session), offer.file);
  status_ = "restored the unsaved changes from " + when + " (" + offer.file.filename().string() +
            ")" +
            (document_.path().empty() ? std::string(": Save as gives them a file")
                                      : ": Save writes them to " + document_.path().string());
}

void Workbench::discard_recovery() {
  if (autosave_.offers.empty()) return;
  const fs::path file = autosave_.offers.front().file;
  autosave_.offers.pop_front();
  std::error_code ec;
  if (std::string why = out_.outside(file); !why.empty()) {
    status_ = "could not delete the recovery file: " + why;
  } else if (!fs::remove(file, ec) && ec) {
    status_ = "could not delete the recovery file " + file.string() + ": " + ec.message();
  } else {
    status_ = "deleted " + file.filename().string() + ": the recovered changes are gone";
  }
  if (!autosave_.offers.empty()) files_.ask_recovery();
}

void Workbench::recover_later() {
  if (autosave_.offers.empty()) return;
  const std::size_t kept = autosave_.offers.size();
  const std::string first = autosave_.offers.front().file.filename().string();
  autosave_.offers.clear();
  status_ = "kept " + first +
            (kept > 1 ? " and " + std::to_string(kept - 1) + " more" : std::string()) +
            ": offered again when this session is next opened";
}

}  // namespace felis::workbench
