// The graph's memory: Pool and huge_pages keep every element through growth,
// from the C library's small blocks to huge-page mappings that move by mremap,
// and a mapping is one the kernel may back with huge pages.
#include <sbmpc/core/huge_pages.hpp>
#include <sbmpc/core/pool.hpp>

#include <catch2/catch.hpp>

#include <cstdint>
#include <cstring>
#include <fstream>
#include <iterator>
#include <sstream>
#include <string>
#include <vector>

namespace {

namespace hp = sbmpc::huge_pages;

std::uint64_t value(std::uint64_t i) { return i * 0x9E3779B97F4A7C15ULL ^ (i >> 7); }

bool huge_aligned(const void* p) { return reinterpret_cast<std::uintptr_t>(p) % hp::huge_page == 0; }

/// The "THPeligible" line of /proc/self/smaps for the mapping holding p, or "" if none.
std::string thp_eligible(const void* p) {
  std::ifstream smaps("/proc/self/smaps");
  const auto a = reinterpret_cast<std::uintptr_t>(p);
  std::string line;
  bool inside = false;
  while (std::getline(smaps, line)) {
    std::uintptr_t lo = 0, hi = 0;
    char dash = 0;
    std::istringstream head(line);
    if (head >> std::hex >> lo >> dash >> hi && dash == '-') {
      inside = lo <= a && a < hi;
      continue;
    }
    if (inside && line.rfind("THPeligible:", 0) == 0) return line;
  }
  return "";
}

/// The kernel's THP mode, e.g. "madvise" (the bracketed word), or "" if unknown.
std::string thp_mode() {
  std::ifstream f("/sys/kernel/mm/transparent_hugepage/enabled");
  std::string s((std::istreambuf_iterator<char>(f)), std::istreambuf_iterator<char>());
  const auto l = s.find('['), r = s.find(']');
  return l == std::string::npos || r == std::string::npos ? "" : s.substr(l + 1, r - l - 1);
}

}  // namespace

TEST_CASE("a pool keeps its elements while it grows into huge-page mappings") {
  sbmpc::Pool<std::uint64_t> pool;
  const std::uint64_t n = 3'000'000;  // 24 MB: malloc blocks, then a mapping at 4 MiB, remapped at 8, 16, 32 MiB
  std::size_t regrowths = 0, mapped = 0;
  const std::uint64_t* last = nullptr;
  std::size_t last_capacity = 0;
  for (std::uint64_t i = 0; i < n; ++i) {
    pool.push_back(value(i));
    if (pool.capacity() != last_capacity) {
      ++regrowths;
      last_capacity = pool.capacity();
      last = &pool[0];
      // every element so far is intact after the move
      for (std::uint64_t j = 0; j <= i; j += 997) REQUIRE(pool[j] == value(j));
      if (hp::is_mapped(pool.capacity() * sizeof(std::uint64_t))) {
        ++mapped;
        REQUIRE(huge_aligned(last));
      }
    }
  }
  REQUIRE(pool.size() == n);
  for (std::uint64_t i = 0; i < n; ++i) REQUIRE(pool[i] == value(i));
  REQUIRE(regrowths > 15);
  if (hp::available) REQUIRE(mapped >= 3);

  SECTION("copies and moves of a mapped pool") {
    sbmpc::Pool<std::uint64_t> copy(pool);
    REQUIRE(copy.size() == n);
    REQUIRE(&copy[0] != &pool[0]);
    for (std::uint64_t i = 0; i < n; i += 13) REQUIRE(copy[i] == value(i));
    sbmpc::Pool<std::uint64_t> moved(std::move(copy));
    REQUIRE(moved.size() == n);
    REQUIRE(moved[n - 1] == value(n - 1));
    moved.clear();
    REQUIRE(moved.empty());
    moved.push_back(7);  // keeps its mapping
    REQUIRE(moved[0] == 7);
  }
}

TEST_CASE("huge_pages::grow keeps the used bytes across every kind of block") {
  // nullptr -> malloc -> malloc (realloc) -> mapping -> mapping (remap) -> larger mapping
  const std::vector<std::size_t> sizes = {1000, 3 << 20, (4 << 20) + 8, 9 << 20, 64 << 20};
  std::vector<unsigned char> truth;
  void* p = nullptr;
  std::size_t bytes = 0;
  for (const std::size_t next : sizes) {
    p = hp::grow(p, bytes, next, bytes);
    REQUIRE(p != nullptr);
    if (hp::is_mapped(next)) REQUIRE(huge_aligned(p));
    if (!truth.empty()) REQUIRE(std::memcmp(p, truth.data(), truth.size()) == 0);
    auto* c = static_cast<unsigned char*>(p);
    for (std::size_t i = bytes; i < next; ++i) c[i] = static_cast<unsigned char>(value(i));
    truth.assign(c, c + next);
    bytes = next;
  }
  hp::release(p, bytes);
}

TEST_CASE("a large vector with the huge-page allocator is one the kernel may back with huge pages") {
  hp::Vector<std::uint32_t> v;
  for (std::uint32_t i = 0; i < 4'000'000; ++i) v.push_back(i * 7u);  // 16 MB
  for (std::uint32_t i = 0; i < 4'000'000; ++i) REQUIRE(v[i] == i * 7u);
  if (!hp::available) return;
  REQUIRE(huge_aligned(v.data()));
  const std::string mode = thp_mode();
  const std::string eligible = thp_eligible(v.data());
  INFO("THP mode '" << mode << "', smaps: '" << eligible << "'");
  // With THP "madvise" (Debian's default) only regions marked MADV_HUGEPAGE qualify.
  if ((mode == "madvise" || mode == "always") && !eligible.empty()) REQUIRE(eligible.find('1') != std::string::npos);
  if (mode == "madvise") {  // and a small block, from malloc, is not marked
    const hp::Vector<std::uint32_t> small(100, 1u);
    REQUIRE(thp_eligible(small.data()).find('1') == std::string::npos);
  }
}
