// Test helper of the kill-during-save trial: saves the two trial sessions alternately over one file
// with save_session_atomic until it is killed. Prints "ready" once the first save is complete.
//   felis_save_loop TARGET
#include <cstdio>
#include <exception>

#include "felis/session/files.hpp"
#include "trial_sessions.hpp"

int main(int argc, char** argv) {
  if (argc != 2) {
    std::fprintf(stderr, "usage: felis_save_loop TARGET\n");
    return 2;
  }
  try {
    const felis::Session sessions[2] = {felis::reliability::trial_session(0),
                                        felis::reliability::trial_session(1)};
    felis::save_session_atomic(sessions[0], argv[1]);
    std::printf("ready\n");
    std::fflush(stdout);
    for (unsigned k = 1;; ++k) felis::save_session_atomic(sessions[k % 2], argv[1]);
  } catch (const std::exception& e) {
    std::fprintf(stderr, "felis_save_loop: %s\n", e.what());
    return 1;
  }
}
