// The four shipped models as Python classes (Kinematic2D, Kinematic3D,
// NpsAuv2Decoupled, NpsAuv2Full): dimensions, dynamics, position, default
// bounds and tuning, and each model's parameters / coefficients.
#include <sbmpc/python/bindings.hpp>

#include <sbmpc/models/models.hpp>

#include <string>

namespace sbmpc::python {
namespace {

/// What every model class offers (the DynamicsModel concept and its optional members).
template <DynamicsModel M, class Cls>
void bind_common(Cls& c) {
  // Class constants (also on instances): plain ints and the name, described in the class docstring.
  c.attr("state_dim") = M::state_dim;
  c.attr("input_dim") = M::input_dim;
  c.attr("position_dim") = M::position_dim;
  c.attr("name") = std::string(M::name);
  c.attr("__doc__") = std::string(py::str(c.attr("__doc__"))) + " Class constants: state_dim = " +
                      std::to_string(M::state_dim) + ", input_dim = " + std::to_string(M::input_dim) +
                      ", position_dim = " + std::to_string(M::position_dim) + ", name = '" + std::string(M::name) +
                      "' (the scenario format's `model`).";
  c.def(
      "derivative",
      [](const M& m, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
        return Eigen::VectorXd(m.derivative(fixed<M::state_dim>(x, "x"), fixed<M::input_dim>(u, "u")));
      },
      py::arg("x"), py::arg("u"), "The continuous dynamics x' = f(x, u) (numpy array of state_dim numbers).");
  c.def(
      "position", [](const M& m, const Eigen::VectorXd& x) { return Eigen::VectorXd(m.position(fixed<M::state_dim>(x, "x"))); },
      py::arg("x"), "The position part of state x (position_dim numbers).");
  c.def(
      "default_state_bounds", [](const M& m) { return dyn(m.default_state_bounds()); },
      "The model's default state bounds as a tuple (min, max) of numpy arrays.");
  c.def(
      "default_input_bounds", [](const M& m) { return dyn(m.default_input_bounds()); },
      "The model's default input bounds as a tuple (min, max) of numpy arrays.");
  c.def(
      "default_settings", [](const M& m) { return AnySettings(sbmpc::default_settings(m)); },
      "The model's own planner tuning (Table 4.2 kinematic, Table 4.7 NPS AUV II), grid filled in.");
  c.def(
      "grid_resolution", [](const M& m, double r) { return Eigen::VectorXd(default_grid_resolution(m, r)); },
      py::arg("r"), "Per-coordinate grid cell sizes for the single resolution r (0: coordinate not gridded).");
  c.def(
      "sampling_bounds",
      [](const M& m, const DynBounds& b) {
        return dyn(sbmpc::sampling_bounds(m, fixed_bounds<M::input_dim>(b, "bounds")));
      },
      py::arg("bounds"), "The input box SBMPO samples from for input bounds (min, max) (pinned inputs collapsed).");
  if constexpr (GuardedModel<M>)
    c.def(
        "valid", [](const M& m, const Eigen::VectorXd& x) { return m.valid(fixed<M::state_dim>(x, "x")); },
        py::arg("x"), "The model's state-validity guard (e.g. |theta| below the Euler-angle singularity).");
  c.def("__repr__", [](const M&) { return std::string(M::name) + " model"; });
}

void bind_sampling(py::module_& m) {
  py::class_<models::NpsInputSampling>(m, "NpsInputSampling",
                                       "Which NPS AUV II inputs [delta_r delta_s delta_bp delta_bs n] SBMPO samples; "
                                       "the others are pinned at `pin`.")
      .def(py::init<>(), "Every input sampled.")
      .def_readwrite("sampled", &models::NpsInputSampling::sampled, "Five booleans: sampled or pinned.")
      .def_readwrite("pin", &models::NpsInputSampling::pin, "Value of each pinned input (rad, rpm).")
      .def_static("all", &models::NpsInputSampling::all, "Every input sampled (the full model's default).")
      .def_static("without_bow_planes", &models::NpsInputSampling::without_bow_planes,
                  "delta_r, delta_s, n sampled, the bow planes pinned at 0 (the decoupled model's default).");
}

template <class M, class Cls>
void bind_nps_common(Cls& c) {
  c.def_property("input_sampling", &M::input_sampling, &M::set_input_sampling,
                 "Which inputs SBMPO samples (NpsInputSampling). A planner copies the model when it is made.");
}

}  // namespace

void bind_models(py::module_& m) {
  auto k2 = py::class_<models::Kinematic2D>(m, "Kinematic2D",
                                            "Reduced 2-D kinematic AUV, eq. 4.1: x' = u cos(psi), y' = u sin(psi), "
                                            "psi' = r. State [x y psi], input [u r].");
  k2.def(py::init<>(), "The model (it has no parameters).");
  bind_common<models::Kinematic2D>(k2);

  auto k3 = py::class_<models::Kinematic3D>(m, "Kinematic3D",
                                            "3-D kinematic AUV, eq. 2.10. State [x y z phi theta psi], "
                                            "input [u v w p q r] (body velocities and rates).");
  k3.def(py::init<>(), "The model (it has no parameters).");
  bind_common<models::Kinematic3D>(k3);
  k3.def_static(
        "rotation", &models::Kinematic3D::rotation, py::arg("phi"), py::arg("theta"), py::arg("psi"),
        "J1 of eq. 2.7: the body-to-world rotation Rz(psi) Ry(theta) Rx(phi) (3x3 numpy array).")
      .def_static("euler_rate_matrix", &models::Kinematic3D::euler_rate_matrix, py::arg("phi"), py::arg("theta"),
                  "J2 of eq. 2.9: body rates [p q r] to Euler-angle rates.");

  bind_sampling(m);

  using D = models::NpsAuv2Decoupled;
  auto dec = py::class_<D>(m, "NpsAuv2Decoupled",
                           "Decoupled NPS AUV II (eqs. 2.27-2.29): speed, steering and diving subsystems. "
                           "State [u v w p q r x y z phi theta psi], input [delta_r delta_s delta_bp delta_bs n].");
  auto params = py::class_<D::Params>(dec, "Params", "Coefficients of eqs. 2.27-2.29 (defaults from Table A.1).");
  params.def(py::init<>(), "The default coefficients.")
      .def_readwrite("cd", &D::Params::cd, "Drag coefficient of eq. 2.27.")
      .def_readwrite("alpha", &D::Params::alpha, "alpha of eq. 2.27 [1/m].")
      .def_readwrite("n0", &D::Params::n0, "Design propeller rate [rpm].")
      .def_readwrite("u0", &D::Params::u0, "Design speed [m/s] at n0.")
      .def_readwrite("m1", &D::Params::m1, "Steering mass matrix entry m1.")
      .def_readwrite("m2", &D::Params::m2, "Steering mass matrix entry m2.")
      .def_readwrite("m3", &D::Params::m3, "Steering mass matrix entry m3.")
      .def_readwrite("m4", &D::Params::m4, "Steering mass matrix entry m4.")
      .def_readwrite("y_v", &D::Params::y_v, "Y1 = y_v u.")
      .def_readwrite("y_r", &D::Params::y_r, "Y2 = y_r u.")
      .def_readwrite("y_dr", &D::Params::y_dr, "Y3 = y_dr u^2.")
      .def_readwrite("n_v", &D::Params::n_v, "N1 = n_v u.")
      .def_readwrite("n_r", &D::Params::n_r, "N2 = n_r u.")
      .def_readwrite("n_dr", &D::Params::n_dr, "N3 = n_dr u^2.")
      .def_readwrite("a_qq", &D::Params::a_qq, "dq'/dq of eq. 2.29.")
      .def_readwrite("a_qtheta", &D::Params::a_qtheta, "dq'/dtheta of eq. 2.29.")
      .def_readwrite("b_q", &D::Params::b_q, "dq'/d delta_s of eq. 2.29.")
      .def("beta", &D::Params::beta, "beta = u0^2 / n0^2 of eq. 2.27.");
  dec.def(py::init<>(), "The model with the default coefficients.")
      .def(py::init<const D::Params&>(), py::arg("params"), "The model with the given coefficients.")
      .def_property_readonly(
          "params", [](const D& d) { return d.params(); },
          "A copy of the model's coefficients (make a new model to change them).");
  bind_common<D>(dec);
  bind_nps_common<D>(dec);

  using F = models::NpsAuv2Full;
  auto full = py::class_<F>(m, "NpsAuv2Full",
                            "Full nonlinear 6-DOF NPS AUV II (eqs. 2.21-2.26, Table A.1 coefficients). "
                            "State [u v w p q r x y z phi theta psi], input [delta_r delta_s delta_bp delta_bs n].");
  full.def(py::init<>(), "The model with the exact inverse of mass_matrix().")
      .def(py::init([](const Eigen::MatrixXd& inv) {
             if (inv.rows() != 6 || inv.cols() != 6)
               throw std::invalid_argument("inverse_mass: expected a 6x6 matrix, got " + std::to_string(inv.rows()) +
                                           "x" + std::to_string(inv.cols()));
             return F(F::Matrix6(inv));
           }),
           py::arg("inverse_mass"), "The model with the given 6x6 inverse mass matrix.")
      .def_property_readonly("inverse_mass", &F::inverse_mass, "The inverse mass matrix in use (6x6).")
      .def_static("mass_matrix", &F::mass_matrix, "The constant 6x6 rigid-body + added-mass matrix.")
      .def_static("mss_rounded_inverse_mass", &F::mss_rounded_inverse_mass,
                  "The inverse mass matrix of MSS npsauv.m, rounded to 4 significant figures.")
      .def(
          "generalized_forces",
          [](const F& f, const Eigen::VectorXd& x, const Eigen::VectorXd& u) {
            return Eigen::VectorXd(f.generalized_forces(fixed<12>(x, "x"), fixed<5>(u, "u")));
          },
          py::arg("x"), py::arg("u"), "tau(x, u) with M nu' = tau (6 numbers).");
  bind_common<F>(full);
  bind_nps_common<F>(full);
}

}  // namespace sbmpc::python
