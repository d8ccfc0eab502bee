// The document's states, undo/redo and saved marker (the rules are in document.hpp).
#include "felis/workbench/document.hpp"

#include <utility>

namespace felis::workbench {

Document::Document(const Session& initial) {
  reset(initial, {}, {});
}

void Document::reset(const Session& session, RunRecord run, std::filesystem::path path) {
  states_.clear();
  states_.push_back({session, std::move(run), ""});
  index_ = 0;
  saved_ = 0;
  live_ = session;
  saved_live_ = session;
  path_ = std::move(path);
  ++revision_;
}

void Document::commit(const Session& edited, RunRecord run, std::string what) {
  states_.resize(index_ + 1);
  // An edit that leaves the redo branch behind makes a saved state on that branch unreachable.
  if (saved_ > index_) saved_ = static_cast<std::size_t>(-1);
  states_.push_back({edited, std::move(run), std::move(what)});
  ++index_;
  live_ = edited;
  ++revision_;
}

void Document::record_run(const Session& with_best, RunRecord run, std::string what) {
  const DocumentState& now = current();
  if (run.same_as(now.run) &&
      with_best.controls.coefficients == now.session.controls.coefficients) {
    live_ = with_best;
    ++revision_;
    return;
  }
  Session session = now.session;  // the settings are the state's; the knots are the run's best
  session.controls = with_best.controls;
  commit(session, std::move(run), std::move(what));
}

const DocumentState& Document::undo() {
  if (index_ > 0) --index_;
  live_ = states_[index_].session;
  ++revision_;
  return states_[index_];
}

const DocumentState& Document::redo() {
  if (index_ + 1 < states_.size()) ++index_;
  live_ = states_[index_].session;
  ++revision_;
  return states_[index_];
}

std::string Document::undo_label() const {
  return can_undo() ? states_[index_].what : std::string();
}

std::string Document::redo_label() const {
  return can_redo() ? states_[index_ + 1].what : std::string();
}

void Document::mark_saved(std::filesystem::path path) {
  path_ = std::move(path);
  saved_ = index_;
  saved_live_ = live_;
}

bool Document::modified() const {
  // Only the knots move the live session without a state (a run's best, a drag in progress).
  return saved_ != index_ || live_.controls.coefficients != saved_live_.controls.coefficients;
}

}  // namespace felis::workbench
