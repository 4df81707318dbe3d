#pragma once
// The pieces of the _dasray extension module, one file each.
#include <pybind11/pybind11.h>

namespace dasray::python {

namespace py = pybind11;

void bind_errors(py::module_& m);   // errors.cpp: dasray::Error / CLI11 errors -> Python exceptions
void bind_volume(py::module_& m);   // volume_binding.cpp: Volume, read, phantom
void bind_render(py::module_& m);   // render_binding.cpp: render with the GIL released
void bind_library(py::module_& m);  // library_binding.cpp: transfer functions, metrics
void bind_slice(py::module_& m);    // slice_binding.cpp: slices (MPR) and thick slabs

}  // namespace dasray::python
