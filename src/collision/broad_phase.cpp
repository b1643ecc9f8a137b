/// \file
/// Building the uniform grid (see broad_phase.hpp).
#include "broad_phase.hpp"

namespace sbmpc::collision::detail {

template <int D>
void UniformGrid<D>::build(const std::vector<Item>& aabbs) {
  start.clear();
  mid.clear();
  items.clear();
  ids.clear();
  boxes.clear();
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
  // World::add keeps every AABB within +-max_coordinate, so the extent is finite; cell
  // coordinates are still clamped as doubles before becoming ints (a NaN is otherwise UB).
  double cell = 0.3 * edges[edges.size() / 2];
  cell = std::max(cell, world.sizes().maxCoeff() / (max_cells_per_axis - 1));
  reach = 0.5 * cell;
  lo = world.min().array() - reach;
  inv_cell = 1.0 / cell;
  auto clamp_cell = [](double f, int n_axis) {
    if (!(f >= 0.0)) return 0;  // NaN too
    if (f >= static_cast<double>(n_axis - 1)) return n_axis - 1;
    return static_cast<int>(f);
  };
  std::size_t total = 1;
  for (int i = 0; i < D; ++i) {
    n[i] = std::max(1, clamp_cell(std::ceil((world.sizes()[i] + 2.0 * reach) * inv_cell), max_cells_per_axis + 1));
    total *= static_cast<std::size_t>(n[i]);
  }
  auto cell_range = [&](const Vec<D>& bmin, const Vec<D>& bmax, std::array<int, D>& c0, std::array<int, D>& c1) {
    for (int i = 0; i < D; ++i) {
      c0[i] = clamp_cell(std::floor(cell_coord(bmin, i)), n[i]);
      c1[i] = clamp_cell(std::floor(cell_coord(bmax, i)), n[i]);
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
  ids.reserve(aabbs.size());
  boxes.reserve(aabbs.size());
  for (const auto& [item, box] : aabbs) {
    const auto j = static_cast<std::uint32_t>(ids.size());
    ids.push_back(item);
    boxes.push_back(box);
    for_cells(box, [&](std::size_t c, bool core) { items[core ? core_fill[c]++ : rim_fill[c]++] = j; });
  }
}

template struct UniformGrid<2>;
template struct UniformGrid<3>;

}  // namespace sbmpc::collision::detail
