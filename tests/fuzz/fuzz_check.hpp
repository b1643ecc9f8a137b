#pragma once
// Shared by the fuzz entry functions (tests/fuzz/fuzz_*.cpp): a property that
// does not hold is a bug, reported on stderr and turned into a crash so that
// libFuzzer (and the corpus replay, replay_main.cpp) stops on it.
#include <cstdio>
#include <cstdlib>
#include <string_view>

namespace sbmpc::fuzz {

[[noreturn]] inline void property_failed(std::string_view what, std::string_view detail = {}) {
  std::fprintf(stderr, "fuzz property failed: %.*s%s%.*s\n", static_cast<int>(what.size()), what.data(),
               detail.empty() ? "" : ": ", static_cast<int>(detail.size()), detail.data());
  std::abort();
}

/// A rejection must name what is wrong: a non-empty message.
inline void check_message(const char* what) {
  if (what == nullptr || *what == '\0') property_failed("ScenarioError with an empty message");
}

}  // namespace sbmpc::fuzz
