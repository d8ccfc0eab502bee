// Continuation along a study's parameter: after the independent starts, each point is tried again
// from its neighbours' optima mapped onto it (the flip time's exact time rescaling, or a
// neighbouring τ's optimum as it is), and the better of what it had and what came is kept.
//
// The points are chains (one per basis, or one for all τ). The search runs in waves: wave k tries,
// at every point, each neighbour whose best changed in wave k − 1 (wave 1: every neighbour), from
// the bests as they stood after wave k − 1, and applies the winners only when the wave is over. So
// a point's result depends on the points and never on the thread count or the order in which the
// tries end, and a good optimum found anywhere travels one point a wave along its chain until no
// best changes any more (at most kMaxWaves waves). A raised `stop` ends the search at the end of
// the last whole wave: a wave is kept whole or not at all.
#pragma once

#include <atomic>
#include <cstddef>
#include <functional>
#include <optional>
#include <utility>
#include <vector>

#include "commands/study/study.hpp"

namespace felis::app::study {

// A best is replaced only by a candidate better by this much, relative: the polish's round-off
// cannot make two equal optima trade places wave after wave.
inline constexpr double kContinuationMargin = 1e-9;
// Two results are the same optimum when they differ by at most this much, relative: what the
// studies count as a start that "reached" a point's best.
inline constexpr double kSameOptimum = 1e-4;

struct ContinuationStats {
  int waves = 0;             // waves run to their end
  std::size_t tries = 0;     // candidates tried, over all waves
  std::size_t improved = 0;  // of them, the ones that replaced a best
  bool stopped = false;      // a signal ended the search before it settled
};

// neighbours[i]: the points whose optima are tried at point i (its chain's neighbours).
// attempt(i, j, best[j]) is the candidate at i from j's best (nullopt: nothing to try);
// better(a, b) says whether candidate a beats best b (with kContinuationMargin). Every candidate
// tried at i is appended to tried[i] (when given), in wave order, j ascending within a wave.
template <typename Row>
ContinuationStats continue_along(
    std::vector<Row>& best, const std::vector<std::vector<std::size_t>>& neighbours, int threads,
    const std::atomic<bool>* stop,
    const std::function<std::optional<Row>(std::size_t, std::size_t, const Row&)>& attempt,
    const std::function<bool(const Row&, const Row&)>& better,
    std::vector<std::vector<Row>>* tried = nullptr) {
  const std::size_t n = best.size();
  const int max_waves = static_cast<int>(2 * n + 2);  // each point changes ≤ n times in practice
  ContinuationStats stats;
  std::vector<char> changed(n, 1);
  for (int wave = 1; wave <= max_waves; ++wave) {
    std::vector<std::pair<std::size_t, std::size_t>> tasks;
    for (std::size_t i = 0; i < n; ++i) {
      for (std::size_t j : neighbours[i]) {
        if (changed[j]) tasks.emplace_back(i, j);
      }
    }
    if (tasks.empty()) break;
    std::vector<std::optional<Row>> results(tasks.size());
    const PointsRun run = run_points(tasks.size(), threads, stop, [&](std::size_t k) {
      results[k] = attempt(tasks[k].first, tasks[k].second, best[tasks[k].second]);
      return true;
    });
    if (run.count() != tasks.size()) {
      stats.stopped = true;
      break;
    }
    std::vector<Row> next = best;
    std::vector<char> next_changed(n, 0);
    for (std::size_t k = 0; k < tasks.size(); ++k) {
      if (!results[k]) continue;
      const std::size_t i = tasks[k].first;
      ++stats.tries;
      if (tried) (*tried)[i].push_back(*results[k]);
      if (better(*results[k], next[i])) {
        next[i] = std::move(*results[k]);
        next_changed[i] = 1;
      }
    }
    for (char c : next_changed) stats.improved += static_cast<std::size_t>(c);
    best = std::move(next);
    changed = std::move(next_changed);
    stats.waves = wave;
  }
  return stats;
}

// The neighbours of chains laid out one after another: chain c holds `length` points in order of
// the study's parameter, at index c·length + k (or, with `interleaved`, k·chains + c).
std::vector<std::vector<std::size_t>> chain_neighbours(std::size_t chains, std::size_t length,
                                                       bool interleaved);

}  // namespace felis::app::study
