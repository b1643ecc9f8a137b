#pragma once
// Two plans of the same problem by two ways of searching that must agree bit for
// bit: status, work, cost, every control and every node state.
#include <sbmpc/base/types.hpp>

#include <catch2/catch.hpp>

#include <cstddef>

template <int S, int I>
void require_same_plan(const sbmpc::Plan<S, I>& a, const sbmpc::Plan<S, I>& b) {
  REQUIRE(a.status == b.status);
  CHECK(a.expansions == b.expansions);
  CHECK(a.nodes == b.nodes);
  CHECK(a.refinements == b.refinements);
  CHECK(a.cost == b.cost);
  REQUIRE(a.controls.size() == b.controls.size());
  for (std::size_t i = 0; i < a.controls.size(); ++i) {
    CHECK(a.controls[i].input == b.controls[i].input);
    CHECK(a.controls[i].duration == b.controls[i].duration);
  }
  CHECK(a.node_states == b.node_states);
}
