/// \file
/// Building the uniform grid (see broad_phase.hpp).
#include "broad_phase.hpp"

namespace sbmpc::collision::detail {

template <int D>
void UniformGrid<D>::build(const std::vector<Item>& aabbs) {
  start.clear();
  mid.clear();
  items.clear();
  empty = aabbs.empty();
  if (empty) return;
  Box world;
  std::vector<double> edges;
  edges.reserve(aabbs.size());
  for (const auto& [item, box] : aabbs) {
    world.extend(box);
    edges.push_back(box.sizes().maxCoeff());
  }
  std::nth_element(edges.begin(), edges.begin() + static_cast<std::ptrdiff_t>(edges.size() / 2), edges.end());
  // About a third of the median obstacle size (the best of 0.3 / 0.5 / 0.7 /
  // 1.0 in bench_collision): a cell holds few candidates. Segments up to
  // one cell long (Chebyshev) take the single-list path.
  double cell = 0.3 * edges[edges.size() / 2];
  cell = std::max(cell, world.sizes().maxCoeff() / (max_cells_per_axis - 1));
  reach = 0.5 * cell;
  const Vec<D> grown_lo = world.min().array() - reach;
  const Vec<D> grown_size = world.sizes().array() + 2.0 * reach;
  lo = grown_lo;
  inv_cell = 1.0 / cell;
  std::size_t total = 1;
  for (int i = 0; i < D; ++i) {
    n[i] = std::clamp(static_cast<int>(std::ceil(grown_size[i] * inv_cell)), 1, max_cells_per_axis);
    total *= static_cast<std::size_t>(n[i]);
  }
  auto cell_range = [&](const Vec<D>& bmin, const Vec<D>& bmax, std::array<int, D>& c0, std::array<int, D>& c1) {
    for (int i = 0; i < D; ++i) {
      c0[i] = std::clamp(static_cast<int>(std::floor(cell_coord(bmin, i))), 0, n[i] - 1);
      c1[i] = std::clamp(static_cast<int>(std::floor(cell_coord(bmax, i))), 0, n[i] - 1);
    }
  };
  // fn(cell, core) for every cell of the grown range of `box`.
  auto for_cells = [&](const Box& box, auto&& fn) {
    std::array<int, D> k0{};
    std::array<int, D> k1{};
    std::array<int, D> g0{};
    std::array<int, D> g1{};
    cell_range(box.min(), box.max(), k0, k1);
    cell_range(Vec<D>(box.min().array() - reach), Vec<D>(box.max().array() + reach), g0, g1);
    std::array<int, D> c = g0;
    while (true) {
      bool core = true;
      for (int i = 0; i < D; ++i) core = core && c[i] >= k0[i] && c[i] <= k1[i];
      fn(cell_index(c), core);
      int i = 0;
      for (; i < D; ++i) {
        if (++c[i] <= g1[i]) break;
        c[i] = g0[i];
      }
      if (i == D) break;
    }
  };
  std::vector<std::uint32_t> n_core(total, 0);
  std::vector<std::uint32_t> n_all(total, 0);
  for (const auto& [item, box] : aabbs)
    for_cells(box, [&](std::size_t c, bool core) {
      ++n_all[c];
      if (core) ++n_core[c];
    });
  start.assign(total + 1, 0);
  mid.assign(total, 0);
  for (std::size_t c = 0; c < total; ++c) {
    mid[c] = start[c] + n_core[c];
    start[c + 1] = start[c] + n_all[c];
  }
  items.resize(start[total]);
  std::vector<std::uint32_t> core_fill(start.begin(), start.end() - 1);
  std::vector<std::uint32_t> rim_fill(mid);
  for (const auto& [item, box] : aabbs)
    for_cells(box, [&, it = item](std::size_t c, bool core) { items[core ? core_fill[c]++ : rim_fill[c]++] = it; });
}

template struct UniformGrid<2>;
template struct UniformGrid<3>;

}  // namespace sbmpc::collision::detail
