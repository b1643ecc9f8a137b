// Implicit state grid (sec. 3.3.1.2): quantization, exclusion, one node per cell, storage of occupied cells only.
#include <sbmpc/core/state_grid.hpp>

#include <catch2/catch.hpp>

#include <map>
#include <random>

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
  for (std::uint32_t i = 0; i < 50000; ++i) {
    const auto c = g.cell_of(Vec<2>(d(rng), d(rng)));
    const auto got = g.find_or_insert(c, i);
    const auto [it, inserted] = oracle.emplace(c, i);
    REQUIRE(got == it->second);
    (void)inserted;
  }
  CHECK(g.size() == oracle.size());
  for (const auto& [c, n] : oracle) REQUIRE(g.find(c) == n);
  std::size_t visited = 0;
  g.for_each([&](const StateGrid<2>::Cell& c, std::uint32_t n) {
    ++visited;
    CHECK(oracle.at(c) == n);
  });
  CHECK(visited == oracle.size());
  g.clear();
  CHECK(g.size() == 0);
  CHECK(g.find(oracle.begin()->first) == StateGrid<2>::npos);
}
