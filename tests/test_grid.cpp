// Implicit state grid (sec. 3.3.1.2): quantization, exclusion, one node per cell, storage of occupied cells only.
#include <sbmpc/core/state_grid.hpp>

#include <catch2/catch.hpp>

#include <map>
#include <random>
#include <unordered_map>
#include <vector>

using sbmpc::StateGrid;
using sbmpc::Vec;

TEST_CASE("cells quantize with floor per coordinate", "[grid]") {
  StateGrid<3> g(Vec<3>(0.1, 0.5, 0.0));  // third coordinate excluded
  const auto c = g.cell_of(Vec<3>(0.25, -0.75, 123.0));
  CHECK(c[0] == 2);
  CHECK(c[1] == -2);  // floor(-1.5)
  CHECK(c[2] == 0);
  CHECK(g.cell_of(Vec<3>(0.0, 0.0, -5.0)) == g.cell_of(Vec<3>(0.0999, 0.4999, 99.0)));
  CHECK(g.cell_of(Vec<3>(-0.0001, 0.0, 0.0))[0] == -1);
  // huge values clamp instead of overflowing
  CHECK(g.cell_of(Vec<3>(1e300, -1e300, 0.0))[0] > 1000000000);
}

TEST_CASE("one node per cell; only occupied cells stored; growth keeps entries", "[grid]") {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> d(-50.0, 50.0);
  StateGrid<2> g(Vec<2>::Constant(0.3));
  std::map<StateGrid<2>::Cell, std::uint32_t> oracle;
  std::vector<StateGrid<2>::Cell> cells;  // node i's cell (the caller's side: the grid stores none)
  const auto cell_of_node = [&](std::uint32_t n) { return cells.at(n); };
  for (std::uint32_t i = 0; i < 50000; ++i) {
    const auto c = g.cell_of(Vec<2>(d(rng), d(rng)));
    cells.push_back(c);
    const auto got = g.find_or_insert(c, i, cell_of_node);
    const auto [it, inserted] = oracle.emplace(c, i);
    REQUIRE(got == it->second);
    (void)inserted;
  }
  CHECK(g.size() == oracle.size());
  for (const auto& [c, n] : oracle) REQUIRE(g.find(c, cell_of_node) == n);
  std::size_t visited = 0;
  g.for_each([&](std::uint32_t n) {
    ++visited;
    CHECK(oracle.at(cells.at(n)) == n);
  });
  CHECK(visited == oracle.size());
  // 8-byte slots at a load between 1/4 and 1/2 once grown, plus the occupied slots'
  // 4-byte indices (capacity at most twice the cells): at most 40 bytes per cell.
  CHECK(g.memory_bytes() <= 40 * g.size());
  // likely_node (the search's prefetch guess) is the cell's own node when it sits in its
  // home slot, most of them at this load; any other guess has the cell's 32 hash bits.
  std::size_t home = 0;
  for (const auto& [c, n] : oracle) {
    const auto guess = g.likely_node(StateGrid<2>::hash(c));
    if (guess == n) ++home;
    else if (guess != StateGrid<2>::npos) REQUIRE(StateGrid<2>::hash(cells.at(guess)) == StateGrid<2>::hash(c));
  }
  CHECK(home * 2 > oracle.size());
  CHECK(StateGrid<2>(Vec<2>::Constant(0.3)).likely_node(StateGrid<2>::hash(oracle.begin()->first)) == StateGrid<2>::npos);  // empty
  g.clear();
  CHECK(g.size() == 0);
  CHECK(g.find(oracle.begin()->first, cell_of_node) == StateGrid<2>::npos);
  // clear() resets only the slots it knows occupied: every cell stored (before and
  // after the table grew) must be gone, and a refill after it behaves as a new grid.
  for (const auto& [c, n] : oracle) REQUIRE(g.find(c, cell_of_node) == StateGrid<2>::npos);
  std::size_t left = 0;
  g.for_each([&](std::uint32_t) { ++left; });
  CHECK(left == 0);
  std::map<StateGrid<2>::Cell, std::uint32_t> refill;
  for (std::uint32_t i = 0; i < 3000; ++i) {
    const auto got = g.find_or_insert(cells[i], i, cell_of_node);
    REQUIRE(got == refill.emplace(cells[i], i).first->second);
  }
  CHECK(g.size() == refill.size());
  g.clear();
  for (const auto& [c, n] : refill) REQUIRE(g.find(c, cell_of_node) == StateGrid<2>::npos);
}

TEST_CASE("cells whose stored hash bits collide stay distinct", "[grid]") {
  // Two distinct cells with the same 32 hash bits, found by search (birthday bound:
  // 2^18 cells give about 8 expected pairs). They share a home slot, so each
  // lookup passes over the other's slot with equal hash bits.
  std::unordered_map<std::uint32_t, std::int64_t> seen;
  StateGrid<2>::Cell a{}, b{};
  bool found = false;
  for (std::int64_t i = 0; i < (std::int64_t{1} << 20) && !found; ++i) {
    const StateGrid<2>::Cell c{i, -3};
    const auto [it, inserted] = seen.emplace(StateGrid<2>::hash(c), i);
    if (!inserted) {
      a = {it->second, -3};
      b = c;
      found = true;
    }
  }
  REQUIRE(found);
  REQUIRE(a != b);
  REQUIRE(StateGrid<2>::hash(a) == StateGrid<2>::hash(b));
  StateGrid<2> g(Vec<2>::Constant(1.0));
  const std::vector<StateGrid<2>::Cell> cells{a, b};
  const auto cell_of_node = [&](std::uint32_t n) { return cells.at(n); };
  CHECK(g.find_or_insert(a, 0, cell_of_node) == 0);
  CHECK(g.find(b, cell_of_node) == StateGrid<2>::npos);
  CHECK(g.find_or_insert(b, 1, cell_of_node) == 1);
  CHECK(g.size() == 2);
  CHECK(g.find(a, cell_of_node) == 0);
  CHECK(g.find(b, cell_of_node) == 1);
  CHECK(g.likely_node(StateGrid<2>::hash(b)) == 0);  // a guess by hash bits only: a's node holds b's home slot
}
