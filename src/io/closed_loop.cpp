// `sbmpc run`: a scenario's closed loop and its `sbmpc-run/1` document.
#include <sbmpc/io/closed_loop.hpp>

#include <cstdint>
#include <nlohmann/json.hpp>
#include <type_traits>

#include "json_detail.hpp"

namespace sbmpc::io {

namespace {

using ojson = nlohmann::ordered_json;

/// SplitMix64 (Steele, Lea, Flood 2014): a fixed, portable stream for perturbations.
class SplitMix64 {
 public:
  explicit SplitMix64(std::uint64_t seed) : s_(seed) {}
  std::uint64_t next() {
    std::uint64_t z = (s_ += 0x9E3779B97F4A7C15ull);
    z = (z ^ (z >> 30)) * 0xBF58476D1CE4E5B9ull;
    z = (z ^ (z >> 27)) * 0x94D049BB133111EBull;
    return z ^ (z >> 31);
  }
  /// Uniform in [-1, 1] (53 random bits).
  double symmetric() { return 2.0 * (static_cast<double>(next() >> 11) * 0x1.0p-53) - 1.0; }

 private:
  std::uint64_t s_;
};

template <int N>
ojson vec(const Vec<N>& v) {
  return detail::to_json_array(Eigen::VectorXd(v));
}

template <int S, int I, int P>
std::string run_json(const std::string& scenario, std::string_view model, std::string_view plant,
                     const Settings<S>& settings, const control::Run<S, I, P>& run) {
  ojson j;
  j["format"] = "sbmpc-run/1";
  j["scenario"] = scenario;
  j["model"] = model;
  j["plant"] = plant;
  j["status"] = to_string(run.status);
  j["integrator"] = to_string(settings.integrator);
  j["integration_step"] = settings.integration_step;
  j["controls"] = detail::controls_json(run.controls);
  j["trajectory"] = detail::trajectory_json(run.trajectory);
  ojson replans = ojson::array();
  for (const auto& r : run.replans) {
    ojson e;
    e["t"] = r.t;
    e["status"] = r.planned ? to_string(r.status) : std::string_view("rejected");
    e["planning_time_s"] = r.planning_time_s;
    e["expansions"] = r.expansions;
    e["known_obstacles"] = r.known_obstacles;
    e["mode"] = control::to_string(r.mode);
    e["reused_nodes"] = r.reused_nodes;
    e["rederived_nodes"] = r.rederived_nodes;
    e["over_budget"] = r.over_budget;
    e["retried"] = r.retried;
    e["bare_radius"] = r.bare_radius;
    e["current_estimate"] = vec(r.current_estimate);
    if (!r.horizon.empty()) {
      ojson h = ojson::array();
      for (const auto& p : r.horizon) h.push_back(vec(p));
      e["horizon"] = std::move(h);
    }
    replans.push_back(std::move(e));
  }
  j["replans"] = std::move(replans);
  j["path_length"] = run.path_length;
  ojson revealed = ojson::array();
  for (const auto& [i, t] : run.revealed) revealed.push_back(ojson{{"obstacle", i}, {"t", t}});
  j["revealed"] = std::move(revealed);
  if (std::isfinite(run.min_clearance)) j["min_clearance"] = run.min_clearance;
  return j.dump() + "\n";
}

template <DynamicsModel M>
RunOutcome run_typed_scenario(const TypedScenario<M>& s, const std::optional<control::ControllerOptions>& base) {
  const control::ControllerOptions options = controller_options(s.loop.tuning, base.value_or(control::ControllerOptions{}));
  const std::string plant_name = s.loop.plant.value_or(std::string(M::name));
  std::optional<RunOutcome> out;
  with_model(plant_name, [&](auto t) {
    using Plant = typename decltype(t)::type;
    if constexpr (Plant::state_dim == M::state_dim && Plant::input_dim == M::input_dim &&
                  Plant::position_dim == M::position_dim) {
      Plant plant{};
      if constexpr (std::is_same_v<Plant, M>) plant = s.model;  // with the file's model_parameters
      if (s.loop.perturbation) plant = perturbed(plant, *s.loop.perturbation);
      const auto run = run_typed(s, plant, options);
      out = RunOutcome{run.status, run_json(s.info.name, M::name, Plant::name, s.settings, run)};
    }
  });
  if (!out) throw ScenarioError("plant.model: '" + plant_name + "' cannot drive " + std::string(M::name));
  return std::move(*out);
}

}  // namespace

models::NpsAuv2Decoupled perturbed(const models::NpsAuv2Decoupled& m, const PlantPerturbation& p) {
  SplitMix64 rng(p.seed);
  auto params = m.params();
  auto scale = [&](double& c) { c *= 1.0 + p.scale * rng.symmetric(); };
  // The 17 coefficients of eqs. 2.27-2.29, in the order of the format's model_parameters table.
  for (double* c : {&params.cd, &params.alpha, &params.n0, &params.u0, &params.m1, &params.m2, &params.m3, &params.m4,
                    &params.y_v, &params.y_r, &params.y_dr, &params.n_v, &params.n_r, &params.n_dr, &params.a_qq,
                    &params.a_qtheta, &params.b_q})
    scale(*c);
  models::NpsAuv2Decoupled out(params);
  out.set_input_sampling(m.input_sampling());
  return out;
}

models::NpsAuv2Full perturbed(const models::NpsAuv2Full& m, const PlantPerturbation& p) {
  SplitMix64 rng(p.seed);
  models::NpsAuv2Full::Matrix6 inv = m.inverse_mass();
  for (int r = 0; r < 6; ++r)  // row by row
    for (int c = 0; c < 6; ++c) inv(r, c) *= 1.0 + p.scale * rng.symmetric();
  models::NpsAuv2Full out(inv);
  out.set_input_sampling(m.input_sampling());
  return out;
}

RunOutcome run_scenario(const Scenario& scenario, const std::optional<control::ControllerOptions>& options) {
  return scenario.visit([&](const auto& s) { return run_typed_scenario(s, options); });
}

void write_run(const RunOutcome& run, const std::filesystem::path& path) {
  detail::write_file_atomic(path, run.json);
}

}  // namespace sbmpc::io
