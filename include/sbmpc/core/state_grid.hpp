#pragma once
/// \file
/// The implicit state grid (sec. 3.3.1.2): states are quantized per
/// coordinate, and only occupied cells are stored, in an open-addressing
/// hash table from cell to node index. At most one node per cell.
///
/// A slot is 8 bytes: the low 32 bits of the cell's hash and the node index.
/// The cell itself is not stored: the caller already holds each node's state,
/// so a lookup whose hash bits match asks `cell_of_node(node)` for the stored
/// node's cell and compares it whole (a matching hash alone never decides).
/// Beside the table, the indices of the occupied slots (4 bytes per cell), so
/// that clear() costs the cells stored, not the table: a planner reused after a
/// large search keeps its large table (Table 4.3 family: median plan 1.3 % faster).
#include <sbmpc/base/prefetch.hpp>
#include <sbmpc/base/types.hpp>
#include <sbmpc/core/huge_pages.hpp>

#include <algorithm>
#include <array>
#include <cmath>
#include <cstdint>
#include <limits>
#include <stdexcept>
#include <vector>

namespace sbmpc {

template <int N>
class StateGrid {
 public:
  using Cell = std::array<std::int64_t, N>;  ///< 64-bit: fine grids do not saturate
  static constexpr std::uint32_t npos = std::numeric_limits<std::uint32_t>::max();

  /// \param resolution cell size per coordinate; <= 0 or infinite excludes the coordinate.
  explicit StateGrid(const Vec<N>& resolution = Vec<N>::Constant(0.1)) { set_resolution(resolution); }

  void set_resolution(const Vec<N>& resolution) {
    for (int i = 0; i < N; ++i) {
      const double r = resolution[i];
      if (std::isnan(r)) throw std::invalid_argument("grid_resolution: NaN");
      inv_res_[i] = (r > 0.0 && std::isfinite(r)) ? 1.0 / r : 0.0;
    }
  }

  /// The cell of a state: floor(x_i * (1 / resolution_i)) with the reciprocal
  /// rounded once (this is the cell's definition: it can differ from
  /// floor(x_i / resolution_i) by one cell within an ulp of a boundary), 0 for
  /// excluded coordinates. sbmpc::validate keeps indices below 1e15 (exact
  /// integers in a double) over the state bounds; the clamp only guards
  /// unbounded coordinates.
  [[nodiscard]] Cell cell_of(const Vec<N>& x) const {
    Cell c{};
    constexpr double lim = 4.0e18;  // < 2^63
    for (int i = 0; i < N; ++i) {
      const double q = std::floor(x[i] * inv_res_[i]);
      c[static_cast<std::size_t>(i)] = static_cast<std::int64_t>(std::clamp(q, -lim, lim));
    }
    return c;
  }

  /// Node index stored for `cell`, or npos. `cell_of_node(n)` returns the cell
  /// node n was stored under.
  template <class CellOfNode>
  [[nodiscard]] std::uint32_t find(const Cell& cell, CellOfNode&& cell_of_node) const {
    if (slots_.empty()) return npos;
    const auto h = hash(cell);
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      const Slot& s = slots_[i];
      if (s.node == npos) return npos;
      if (s.hash == h && cell_of_node(s.node) == cell) return s.node;
    }
  }

  /// Node index for `cell`; when the cell is empty, stores `new_node` and returns it.
  template <class CellOfNode>
  std::uint32_t find_or_insert(const Cell& cell, std::uint32_t new_node, CellOfNode&& cell_of_node) {
    return find_or_insert(cell, hash(cell), new_node, cell_of_node);
  }
  /// The same with `h` = hash(cell) already computed (an expansion hashes each end cell once).
  template <class CellOfNode>
  std::uint32_t find_or_insert(const Cell& cell, std::uint32_t h, std::uint32_t new_node, CellOfNode&& cell_of_node) {
    if ((size_ + 1) * 2 > slots_.size()) grow();
    for (std::size_t i = h & mask_;; i = (i + 1) & mask_) {
      Slot& s = slots_[i];
      if (s.node == npos) {
        s = Slot{h, new_node};
        ++size_;
        used_.push_back(static_cast<std::uint32_t>(i));
        return new_node;
      }
      if (s.hash == h && cell_of_node(s.node) == cell) return s.node;
    }
  }

  /// Start loading the home slot of the cell whose hash() is `h` into the cache (a
  /// hint: the table is unchanged).
  void prefetch(std::uint32_t h) const {
    if (!slots_.empty()) sbmpc::prefetch(&slots_[h & mask_]);
  }
  /// The node in the home slot of the cell whose hash() is `h` when the slot's hash
  /// bits are `h`, else npos: a guess for prefetching only (the cell is not
  /// compared; see find()).
  [[nodiscard]] std::uint32_t likely_node(std::uint32_t h) const {
    if (slots_.empty()) return npos;
    const Slot& s = slots_[h & mask_];
    return s.hash == h ? s.node : npos;
  }

  /// The 32 hash bits a slot keeps for `cell` (its table index is their low bits).
  [[nodiscard]] static std::uint32_t hash(const Cell& c) {
    std::uint64_t h = 0x9E3779B97F4A7C15ULL;
    for (const std::int64_t v : c) {
      h ^= static_cast<std::uint64_t>(v);
      h *= 0xBF58476D1CE4E5B9ULL;
      h ^= h >> 31;
    }
    return static_cast<std::uint32_t>(h);
  }

  /// Number of occupied cells.
  [[nodiscard]] std::size_t size() const { return size_; }
  /// Bytes held by the table (by capacity).
  [[nodiscard]] std::size_t memory_bytes() const {
    return slots_.capacity() * sizeof(Slot) + used_.capacity() * sizeof(std::uint32_t);
  }

  /// Forget every cell (only the occupied slots are touched); keeps capacity.
  void clear() {
    if (size_ == 0) return;
    for (const std::uint32_t i : used_) slots_[i].node = npos;
    used_.clear();
    size_ = 0;
  }

  /// Make room for n cells without rehashing.
  void reserve(std::size_t n) {
    while (slots_.size() < 2 * n) grow();
  }

  /// Visit every stored node index.
  template <class F>
  void for_each(F&& f) const {
    for (const auto& s : slots_)
      if (s.node != npos) f(s.node);
  }

 private:
  struct Slot {
    std::uint32_t hash = 0;
    std::uint32_t node = npos;
  };

  /// Double the table (at least 1024 slots); entries move by their stored hash
  /// bits alone. Past 2^32 slots the index simply stops using the higher bits.
  void grow() {
    huge_pages::Vector<Slot> old = std::move(slots_);
    const std::size_t cap = old.empty() ? 1024 : 2 * old.size();
    slots_.assign(cap, Slot{});
    mask_ = cap - 1;
    used_.clear();
    for (const auto& s : old) {
      if (s.node == npos) continue;
      std::size_t i = s.hash & mask_;
      while (slots_[i].node != npos) i = (i + 1) & mask_;
      slots_[i] = s;
      used_.push_back(static_cast<std::uint32_t>(i));
    }
  }

  Vec<N> inv_res_ = Vec<N>::Zero();
  huge_pages::Vector<Slot> slots_;  ///< on huge pages once large
  std::vector<std::uint32_t> used_;  ///< indices of the occupied slots (clear() resets only these)
  std::size_t mask_ = 0;
  std::size_t size_ = 0;
};

}  // namespace sbmpc
