// _dasray: the compiled half of the dasray package (python/dasray/__init__.py is the other).
#include "bindings.h"

PYBIND11_MODULE(_dasray, m) {
  m.doc() = "dasray's C++ library: volumes, rendering, transfer functions, metrics";
  dasray::python::bind_errors(m);
  dasray::python::bind_volume(m);
  dasray::python::bind_render(m);
  dasray::python::bind_library(m);
  dasray::python::bind_slice(m);
}
