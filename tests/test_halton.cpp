// Halton sequence (sec. 3.3.1.1) against published values and its incremental property.
#include <sbmpc/sampling/halton.hpp>

#include <catch2/catch.hpp>

#include <array>
#include <vector>

using sbmpc::radical_inverse;

TEST_CASE("radical inverse matches the van der Corput values", "[halton]") {
  // base 2: 1/2, 1/4, 3/4, 1/8, 5/8, 3/8, 7/8, 1/16
  const std::array<double, 8> b2 = {0.5, 0.25, 0.75, 0.125, 0.625, 0.375, 0.875, 0.0625};
  for (std::size_t i = 0; i < b2.size(); ++i) CHECK(radical_inverse(i + 1, 2) == b2[i]);
  // base 3: 1/3, 2/3, 1/9, 4/9, 7/9, 2/9, 5/9, 8/9, 1/27
  const std::array<double, 9> b3 = {1. / 3, 2. / 3, 1. / 9, 4. / 9, 7. / 9, 2. / 9, 5. / 9, 8. / 9, 1. / 27};
  for (std::size_t i = 0; i < b3.size(); ++i) CHECK(radical_inverse(i + 1, 3) == Approx(b3[i]).epsilon(1e-15));
  // base 5, index 7 = "12" -> 2/5 + 1/25
  CHECK(radical_inverse(7, 5) == Approx(0.44).epsilon(1e-15));
  CHECK(radical_inverse(0, 7) == 0.0);
}

TEST_CASE("2-D Halton points are the published sequence", "[halton]") {
  // Halton (2,3): (1/2,1/3) (1/4,2/3) (3/4,1/9) (1/8,4/9) (5/8,7/9) (3/8,2/9)
  const std::array<std::array<double, 2>, 6> ref = {
      {{0.5, 1. / 3}, {0.25, 2. / 3}, {0.75, 1. / 9}, {0.125, 4. / 9}, {0.625, 7. / 9}, {0.375, 2. / 9}}};
  sbmpc::HaltonSampler<2> h;  // starts at index 1
  for (const auto& r : ref) {
    const auto p = h.next_unit();
    CHECK(p[0] == Approx(r[0]).epsilon(1e-15));
    CHECK(p[1] == Approx(r[1]).epsilon(1e-15));
  }
}

TEST_CASE("Halton sampling is incremental and scaled into the bounds", "[halton]") {
  const sbmpc::Bounds<3> b{sbmpc::Vec<3>(0.0, -1.0, 10.0), sbmpc::Vec<3>(2.0, 1.0, 20.0)};
  std::vector<sbmpc::Vec<3>> all(15), first(10), more(5);
  sbmpc::HaltonSampler<3> a;
  a.generate(b, all);
  sbmpc::HaltonSampler<3> c;
  c.generate(b, first);
  c.generate(b, more);  // adding samples continues the same sequence
  for (int i = 0; i < 10; ++i) CHECK(all[static_cast<std::size_t>(i)] == first[static_cast<std::size_t>(i)]);
  for (int i = 0; i < 5; ++i) CHECK(all[static_cast<std::size_t>(10 + i)] == more[static_cast<std::size_t>(i)]);
  for (const auto& p : all) CHECK(b.contains(p));
  // first point is the centre-ish (1/2, 1/3, 1/5) of the unit cube, scaled
  CHECK(all[0][0] == Approx(1.0));
  CHECK(all[0][1] == Approx(-1.0 + 2.0 / 3.0));
  CHECK(all[0][2] == Approx(12.0));
}

TEST_CASE("Halton points stratify: 2^k points fill every dyadic interval once", "[halton]") {
  sbmpc::HaltonSampler<2> h(0);
  std::array<int, 64> bins{};
  for (int i = 0; i < 64; ++i) ++bins[static_cast<std::size_t>(h.next_unit()[0] * 64.0)];
  for (int n : bins) CHECK(n == 1);
  // base 3 coordinate: 81 points, each of the 81 triadic intervals once
  sbmpc::HaltonSampler<2> g(0);
  std::array<int, 81> tri{};
  for (int i = 0; i < 81; ++i) ++tri[static_cast<std::size_t>(g.next_unit()[1] * 81.0 + 1e-9)];
  for (int n : tri) CHECK(n == 1);
}

TEST_CASE("Halton sampling refuses unbounded inputs", "[halton]") {
  sbmpc::Bounds<2> b;  // infinite by default
  std::vector<sbmpc::Vec<2>> out(3);
  sbmpc::HaltonSampler<2> h;
  CHECK_THROWS_WITH(h.generate(b, out), Catch::Contains("input_bounds"));
}
