// Indexed heap (Algorithm 2's priority queue) against std::multiset under random operations.
#include <sbmpc/core/indexed_heap.hpp>

#include <catch2/catch.hpp>

#include <map>
#include <random>
#include <set>
#include <utility>

using sbmpc::IndexedHeap;
using sbmpc::Key;

TEST_CASE("keys order lexicographically (eq. 3.7)", "[heap]") {
  CHECK(Key{1.0, 5.0} < Key{2.0, 0.0});
  CHECK(Key{1.0, 1.0} < Key{1.0, 2.0});
  CHECK_FALSE(Key{1.0, 2.0} < Key{1.0, 2.0});
}

TEST_CASE("indexed heap agrees with a multiset oracle", "[heap]") {
  const unsigned seed = GENERATE(1u, 2u, 3u, 42u);
  INFO("seed " << seed);
  std::mt19937 rng(seed);
  std::uniform_int_distribution<int> item_d(0, 199), op_d(0, 9), key_d(0, 20);
  IndexedHeap heap;
  std::map<std::uint32_t, Key> keys;
  auto cmp = [](const std::pair<Key, std::uint32_t>& a, const std::pair<Key, std::uint32_t>& b) {
    return a.first < b.first || (a.first == b.first && a.second < b.second);
  };
  std::set<std::pair<Key, std::uint32_t>, decltype(cmp)> oracle(cmp);
  for (int step = 0; step < 20000; ++step) {
    const int op = op_d(rng);
    const auto item = static_cast<std::uint32_t>(item_d(rng));
    if (op < 5) {  // insert or change key (decrease or increase)
      const Key k{static_cast<double>(key_d(rng)), static_cast<double>(key_d(rng))};
      if (keys.count(item)) oracle.erase({keys[item], item});
      keys[item] = k;
      oracle.insert({k, item});
      heap.push_or_update(item, k);
    } else if (op < 7) {
      if (keys.count(item)) {
        oracle.erase({keys[item], item});
        keys.erase(item);
      }
      heap.remove(item);
    } else if (op < 9 && !oracle.empty()) {
      const auto top = heap.top();
      // the top's key is the minimum key (ties may pick any item of equal key)
      REQUIRE(heap.top_key() == oracle.begin()->first);
      REQUIRE(keys.at(top) == oracle.begin()->first);
      const auto popped = heap.pop();
      REQUIRE(popped == top);
      oracle.erase({keys[popped], popped});
      keys.erase(popped);
    }
    REQUIRE(heap.size() == oracle.size());
    REQUIRE(heap.contains(item) == (keys.count(item) == 1));
    if (keys.count(item)) REQUIRE(heap.key_of(item) == keys[item]);
  }
  heap.clear();
  CHECK(heap.empty());
  for (std::uint32_t i = 0; i < 200; ++i) CHECK_FALSE(heap.contains(i));
}
