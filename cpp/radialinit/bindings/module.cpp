// The extension module radialinit._core: thin, each area binds itself.
#include <pybind11/pybind11.h>

namespace py = pybind11;

namespace radialinit {
void bind_solvers(py::module_& m);
void bind_robust(py::module_& m);
void bind_poly(py::module_& m);
}

PYBIND11_MODULE(_core, m) {
  m.doc() = "radialinit C++ core: radial-distortion epipolar solvers and robust estimation";
  radialinit::bind_solvers(m);
  radialinit::bind_robust(m);
  radialinit::bind_poly(m);
}
