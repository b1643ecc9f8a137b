// Model evaluation cost: one derivative of each NPS AUV II model (eqs. 2.21-2.26
// full, 2.27-2.29 decoupled) and one Euler step of the 2-D kinematic model
// (eq. 4.1). Inputs cycle through a fixed set of states so the branch
// predictor and the optimiser see realistic, varying data.
#include <sbmpc/core/integrate.hpp>
#include <sbmpc/models/kinematic2d.hpp>
#include <sbmpc/models/nps_auv2_decoupled.hpp>
#include <sbmpc/models/nps_auv2_full.hpp>

#include <benchmark/benchmark.h>

#include <cstddef>
#include <random>
#include <vector>

namespace {

constexpr std::size_t n_samples = 1024;  // power of two, cycled through

template <int N>
std::vector<sbmpc::Vec<N>> random_vectors(const sbmpc::Vec<N>& lo, const sbmpc::Vec<N>& hi,
                                          unsigned seed) {
  std::mt19937_64 rng(seed);
  std::uniform_real_distribution<double> uni(0.0, 1.0);
  std::vector<sbmpc::Vec<N>> out(n_samples);
  for (auto& v : out)
    for (int i = 0; i < N; ++i) v[i] = lo[i] + (hi[i] - lo[i]) * uni(rng);
  return out;
}

// The reference data's sample ranges (tests/data/nps_auv2/README.md).
struct NpsSamples {
  std::vector<sbmpc::Vec<12>> x;
  std::vector<sbmpc::Vec<5>> u;
  NpsSamples() {
    sbmpc::Vec<12> lo, hi;
    lo << 0.5, -0.5, -0.5, -0.1, -0.1, -0.1, -50, -50, -20, -0.3, -0.3, -3.14;
    hi << 2.5, 0.5, 0.5, 0.1, 0.1, 0.1, 50, 50, 20, 0.3, 0.3, 3.14;
    x = random_vectors<12>(lo, hi, 7);
    const double fin = 0.35;
    sbmpc::Vec<5> ulo, uhi;
    ulo << -fin, -fin, -fin, -fin, 300.0;
    uhi << fin, fin, fin, fin, 1500.0;
    u = random_vectors<5>(ulo, uhi, 11);
  }
};

template <class Model>
void bench_derivative(benchmark::State& state, const Model& model) {
  static const NpsSamples s;
  std::size_t i = 0;
  for (auto _ : state) {
    const auto k = i++ & (n_samples - 1);
    auto d = model.derivative(s.x[k], s.u[k]);
    benchmark::DoNotOptimize(d);
  }
}

void BM_NpsAuv2Full_derivative(benchmark::State& state) {
  const sbmpc::models::NpsAuv2Full model;
  bench_derivative(state, model);
}
BENCHMARK(BM_NpsAuv2Full_derivative);

void BM_NpsAuv2Decoupled_derivative(benchmark::State& state) {
  const sbmpc::models::NpsAuv2Decoupled model;
  bench_derivative(state, model);
}
BENCHMARK(BM_NpsAuv2Decoupled_derivative);

void BM_Kinematic2D_euler_step(benchmark::State& state) {
  const sbmpc::models::Kinematic2D model;
  const auto x = random_vectors<3>(sbmpc::Vec<3>(-5, -5, -6.28), sbmpc::Vec<3>(30, 30, 6.28), 3);
  const auto u = random_vectors<2>(sbmpc::Vec<2>(0, -0.26), sbmpc::Vec<2>(2, 0.26), 5);
  std::size_t i = 0;
  for (auto _ : state) {
    const auto k = i++ & (n_samples - 1);
    auto next = sbmpc::integrate_step(model, sbmpc::Integrator::euler, x[k], u[k], 0.1);
    benchmark::DoNotOptimize(next);
  }
}
BENCHMARK(BM_Kinematic2D_euler_step);

}  // namespace
