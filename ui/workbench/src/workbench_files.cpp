// The workbench's files: Save and Save as (asking before another file is replaced), the recent
// list, writes confined to a script's --out, Open and New behind the unsaved-changes prompt, Quit.
#include <system_error>
#include <utility>

#include "felis/session/files.hpp"
#include "felis/workbench/workbench.hpp"

namespace felis::workbench {

void Workbench::save_as(const std::filesystem::path& path) {
  if (std::string why = out_.outside(path); !why.empty()) throw SessionError("", "", why);
  // Saving rewrites the recent list too: refused before anything is written.
  if (!recent_.storage().empty()) {
    if (std::string why = out_.outside(recent_.storage()); !why.empty()) {
      throw SessionError("", "", "the recent list " + why);
    }
  }
  const Session out = session_with_run();
  save_session_atomic(out, path);
  if (out_.confined()) written_.push_back(path);
  document_.mark_saved(path);
  view_dirty_ = true;  // the title names the file
  status_ = "saved " + path.string();
  // Saved: the recovery file has nothing left to recover; the next one starts from this file.
  drop_recovery_file();
  autosave_.original = file_stamp(path);
  remember(path);
}

void Workbench::save() {
  if (document_.path().empty()) {
    throw SessionError("", "", "the session has no file yet: use Save as");
  }
  save_as(document_.path());
}

void Workbench::save_as_from_prompt(const std::filesystem::path& path) {
  // Another file that exists is replaced only when the user says so (its own file is Save). A
  // path a script may not write is refused at once, without a question.
  if (!out_.outside(path).empty()) {
    save_from_ui(path);
    return;
  }
  std::error_code ec;
  const bool exists = std::filesystem::exists(std::filesystem::symlink_status(path, ec));
  const bool own =
      !document_.path().empty() && std::filesystem::equivalent(path, document_.path(), ec);
  if (exists && !own) {
    files_.ask_replace(path);
    return;
  }
  save_from_ui(path);
}

bool Workbench::save_from_ui(const std::filesystem::path& path) {
  try {
    save_as(path);
    return true;
  } catch (const SessionError& e) {
    status_ = std::string("could not save: ") + e.what();
    if (out_.confined()) write_error_ = e.what();
    return false;
  }
}

void Workbench::remember(const std::filesystem::path& path) {
  const std::filesystem::path& storage = recent_.storage();
  if (out_.confined() && !storage.empty()) {
    if (std::string why = out_.outside(storage); !why.empty()) {
      write_error_ = "the recent list " + why;
      return;
    }
  }
  if (std::string warning = recent_.add(path); !warning.empty()) {
    status_ += " (" + warning + ")";
  } else if (out_.confined() && !storage.empty()) {
    written_.push_back(storage);
  }
}

std::filesystem::path Workbench::file_for(const std::filesystem::path& path) const {
  if (path.empty() || out_.outside(path).empty()) return path;
  return out_.root() / path.filename();
}

void Workbench::confine_writes(OutDir out) {
  out_ = std::move(out);
  document_.set_path(file_for(document_.path()));
  view_dirty_ = true;
}

void Workbench::confine_files(OutDir root) {
  confine_writes(std::move(root));
  reads_confined_ = true;
}

void Workbench::check_read(const std::filesystem::path& path) const {
  if (!reads_confined_) return;
  if (std::string why = out_.outside(path); !why.empty()) throw SessionError("", "", why);
}

std::vector<std::filesystem::path> Workbench::take_written() {
  return std::exchange(written_, {});
}

std::string Workbench::take_write_error() {
  return std::exchange(write_error_, {});
}

bool Workbench::modified() const {
  // A run in progress has moved on from every state (its outcome becomes one when it ends).
  return document_.modified() || (snapshot_->running && snapshot_->has_run());
}

void Workbench::open_path(const std::filesystem::path& path) {
  try {
    check_read(path);
    Session loaded = load_session(path);
    open(std::move(loaded), path);
    status_ = "opened " + path.string();
    if (!options_.window && !out_.confined()) remember(path);
  } catch (const SessionError& e) {
    status_ = std::string("could not open: ") + e.what();
  }
}

bool Workbench::request_quit() {
  if (!modified()) {
    quit_confirmed_ = true;
    return true;
  }
  start_pending(Pending::kQuit, {});
  return false;
}

void Workbench::start_pending(Pending pending, std::filesystem::path path) {
  request_frames();
  pending_ = pending;
  pending_path_ = std::move(path);
  if (modified()) {
    files_.ask_unsaved();
  } else {
    finish_pending();
  }
}

void Workbench::finish_pending() {
  const Pending pending = pending_;
  pending_ = Pending::kNone;
  // The changes were saved or thrown away (Discard): their recovery file goes with them.
  if (pending != Pending::kNone) drop_recovery_file();
  switch (pending) {
    case Pending::kNone:
      return;
    case Pending::kOpen:
      open_path(pending_path_);
      return;
    case Pending::kNew: {
      try {
        Session preset = load_session(pending_path_);
        open(std::move(preset), {});
        status_ = "new session from " + pending_path_.filename().string() + " (not saved yet)";
      } catch (const SessionError& e) {
        status_ = std::string("could not read the preset: ") + e.what();
      }
      return;
    }
    case Pending::kQuit:
      quit_confirmed_ = true;
      return;
  }
}

// [SECTION] Runner and view model

}  // namespace felis::workbench
