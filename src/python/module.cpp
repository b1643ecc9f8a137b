// The extension module sbmpc._sbmpc: the parts in src/python/*.cpp, bound in
// dependency order (types used in signatures first). The public package is
// src/python/sbmpc/__init__.py.
#include <sbmpc/python/bindings.hpp>

PYBIND11_MODULE(_sbmpc, m) {
  m.doc() = "C++ core of the sbmpc package (Sampling-Based Model Predictive Control); use `import sbmpc`.";
  sbmpc::python::bind_io(m);
  sbmpc::python::bind_models(m);
  sbmpc::python::bind_python_model(m);
  sbmpc::python::bind_world(m);
  sbmpc::python::bind_planner(m);
  sbmpc::python::bind_controller(m);
}
