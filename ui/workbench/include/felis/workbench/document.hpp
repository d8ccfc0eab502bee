// The workbench's document: the session being edited, its file, and its history of states for undo
// and redo, where a state is a session together with the optimiser's run as it was then. Every
// change goes through it, by these rules:
//
// - An edit (a parameter, a knot typed or dragged, a coefficient) makes a new state: the edited
//   session with the run it had (a run in progress goes on with the new settings from its next
//   iteration; the run shown in that state is the one at the moment of the edit).
// - A run's outcome is a state of its own: when the optimiser stops (done, Stop, or an undo during
//   the run), the session with the run's best knots and the run itself (swarm, polish, history)
//   become the current state, labelled with its iteration and J. So undo after a run goes back to
//   the settings and knots before it together with the run that was there before it, and redo
//   brings the run back: no result is ever discarded by undo.
// - While the optimiser runs (or a knot is being dragged) the live session moves (the knots follow
//   the best) without making states; the run's end or the drag's end records one.
// - Undo or redo during a run first ends the run (its outcome becomes a state, as above) and then
//   moves from there.
// - Opening a file starts a new history whose one state is the file; saving marks the current
//   state as the file's. The document is modified when the current state is not the saved one or
//   the live session has moved from it.
#pragma once

#include <cstddef>
#include <cstdint>
#include <filesystem>
#include <memory>
#include <string>
#include <vector>

#include "felis/polish/method.hpp"
#include "felis/session/session.hpp"

namespace felis::workbench {

// A run as a state holds it: immutable and shared (a state is cheap to keep).
struct RunRecord {
  std::shared_ptr<const MethodState> state;  // null: no run
  double seconds = 0.0;                      // its wall time so far
  // The same run: one state, or two equal ones (the runner publishes a fresh copy with every
  // snapshot, also when nothing ran). Its wall time does not count.
  [[nodiscard]] bool same_as(const RunRecord& other) const {
    if (state == other.state) return true;
    return state != nullptr && other.state != nullptr && *state == *other.state;
  }
};

struct DocumentState {
  Session session;  // settings and knots, without the run
  RunRecord run;
  std::string what;  // what made this state ("τ = 100", "optimisation to iteration 40, J = 41.2")
};

class Document {
 public:
  explicit Document(const Session& initial = {});

  // A new history whose one state is this session and run (an opened file, a preset); it counts
  // as saved. path may be empty (not saved yet).
  void reset(const Session& session, RunRecord run, std::filesystem::path path);

  // The session as shown now: the current state's, or where a run or a drag has moved it since.
  [[nodiscard]] const Session& session() const { return live_; }
  [[nodiscard]] Session& live() { return live_; }
  [[nodiscard]] const DocumentState& current() const { return states_[index_]; }

  // An edit: `edited` with `run` (the run at this moment) becomes the current state; redo's states
  // are dropped.
  void commit(const Session& edited, RunRecord run, std::string what);
  // A run's outcome (see the rules above). Nothing is recorded when neither the session nor the
  // run differs from the current state.
  void record_run(const Session& with_best, RunRecord run, std::string what);
  // The live session back to the current state (a drag given up).
  void revert_live() {
    live_ = current().session;
    ++revision_;
  }

  [[nodiscard]] bool can_undo() const { return index_ > 0; }
  [[nodiscard]] bool can_redo() const { return index_ + 1 < states_.size(); }
  // Moves to the state before / after and returns it (the live session becomes its session).
  const DocumentState& undo();
  const DocumentState& redo();
  [[nodiscard]] std::string undo_label() const;  // what undo takes back ("" when nothing)
  [[nodiscard]] std::string redo_label() const;
  [[nodiscard]] std::size_t size() const { return states_.size(); }

  [[nodiscard]] const std::filesystem::path& path() const { return path_; }
  void set_path(std::filesystem::path path) { path_ = std::move(path); }
  // The current state (with the live session) is what the file holds now.
  void mark_saved(std::filesystem::path path);
  // No state is what the file holds (recovered changes shown: modified until saved).
  void forget_saved() { saved_ = static_cast<std::size_t>(-1); }
  [[nodiscard]] bool modified() const;
  // Counts the changes of states and of the current one (reset, commit, a recorded run, undo,
  // redo, a drag given up): with the live knots, whether anything changed since a moment.
  [[nodiscard]] std::uint64_t revision() const { return revision_; }

 private:
  std::vector<DocumentState> states_;
  std::size_t index_ = 0;
  std::size_t saved_ = 0;  // states_.size() or more: no state is the file's
  Session live_;
  Session saved_live_;  // the live session when it was saved
  std::filesystem::path path_;
  std::uint64_t revision_ = 0;
};

}  // namespace felis::workbench
