// dasray.Volume, dasray.read and dasray.phantom.
#include <CLI/CLI.hpp>
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <chrono>

#include "bindings.h"
#include "dasray/orientation.h"
#include "dasray/phantom.h"
#include "py_volume.h"
#include "volume_source.h"

namespace dasray::python {
namespace {

Vec3 to_vec3(const py::handle& value, const char* what) {
  const auto items = value.cast<std::vector<double>>();
  if (items.size() != 3)
    throw Error(ErrorKind::argument, std::string(what) + ": " + std::to_string(items.size()) +
                                         " values, expected 3 (x, y, z)");
  return {items[0], items[1], items[2]};
}

// A 3x3 direction matrix (columns: the x, y, z index axes in LPS), orthonormal to 1e-4.
Mat3 to_direction(const py::handle& value) {
  const auto m = py::array_t<double, py::array::c_style | py::array::forcecast>::ensure(value);
  if (!m || m.ndim() != 2 || m.shape(0) != 3 || m.shape(1) != 3)
    throw Error(ErrorKind::argument, "direction: expected a 3x3 matrix whose columns are the x, y, z axes in LPS");
  Mat3 d;
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) d.m[i][j] = m.at(i, j);
  for (int a = 0; a < 3; ++a)
    for (int b = 0; b < 3; ++b) {
      const double expected = a == b ? 1.0 : 0.0;
      if (std::abs(dot(d.column(a), d.column(b)) - expected) > 1e-4)
        throw Error(ErrorKind::argument, "direction: columns are not orthonormal (a rotation or reflection "
                                         "is expected; put the scale in spacing)");
    }
  return d;
}

py::array direction_array(const Mat3& d) {
  py::array_t<double> out({3, 3});
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 3; ++j) out.mutable_at(i, j) = d.m[i][j];
  return out;
}

py::tuple tuple3(Vec3 v) { return py::make_tuple(v.x, v.y, v.z); }

const char* numpy_name(ScalarType type) {
  switch (type) {
    case ScalarType::uint8: return "uint8";
    case ScalarType::uint16: return "uint16";
    case ScalarType::int16: return "int16";
    case ScalarType::float32: return "float32";
  }
  return "uint8";
}

py::dict info_dict(PyVolume& v) {
  py::dict d;
  const Dims dims = v.dims();
  d["dims"] = py::make_tuple(dims.x, dims.y, dims.z);
  d["shape"] = v.array().attr("shape");
  d["axes"] = v.axes();
  d["dtype"] = numpy_name(v.type());
  d["spacing"] = tuple3(v.spacing_mm());
  d["origin"] = tuple3(v.origin_mm());
  d["direction"] = direction_array(v.direction()).attr("tolist")();
  d["space"] = "LPS";
  d["value_range"] = py::make_tuple(v.value_min(), v.value_max());
  d["copied"] = v.copied();
  d["modality"] = v.medical().modality;
  d["description"] = v.medical().description;
  if (v.medical().default_window)
    d["default_window"] = py::make_tuple(v.medical().default_window->width, v.medical().default_window->center);
  d["warnings"] = v.medical().warnings;
  d["cached_gradients"] = v.has_cached(PreparedPart::compact_gradients) || v.has_cached(PreparedPart::exact_gradients);
  d["cached_macrocells"] = v.has_cached(PreparedPart::macrocells);
  d["cached_das_bounds"] = v.has_cached(PreparedPart::das_bounds);
  d["cached_cubic"] = v.has_cached(PreparedPart::bspline_coefficients);
  d["cached_label_scene"] = v.has_label_scene();
  d["label_scenes_built"] = v.label_scenes_built();
  return d;
}

// dasray.read's keyword arguments arrive as `dasray render`'s volume flags, parsed by the
// CLI's own VolumeSource so the names, checks and messages are the command's.
std::shared_ptr<PyVolume> read_volume_args(std::vector<std::string> args) {
  CLI::App app{"dasray.read"};
  cli::VolumeSource source;
  source.add_options(app);
  std::reverse(args.begin(), args.end());
  app.parse(args);
  MedicalInfo info;
  Volume volume;
  {
    py::gil_scoped_release release;
    volume = source.load(&info);
  }
  return PyVolume::from_owned(std::move(volume), std::move(info));
}

}  // namespace

void bind_volume(py::module_& m) {
  py::class_<PyVolume, std::shared_ptr<PyVolume>>(m, "Volume", py::dynamic_attr())
      .def(py::init([](py::array array, const std::string& axes, py::object spacing, py::object origin,
                       py::object direction) {
             return PyVolume::from_array(array, axes, spacing.is_none() ? Vec3{1, 1, 1} : to_vec3(spacing, "spacing"),
                                         origin.is_none() ? Vec3{0, 0, 0} : to_vec3(origin, "origin"),
                                         direction.is_none() ? Mat3::identity() : to_direction(direction));
           }),
           py::arg("array"), py::kw_only(), py::arg("axes") = "zyx", py::arg("spacing") = py::none(),
           py::arg("origin") = py::none(), py::arg("direction") = py::none())
      .def_property_readonly("array", &PyVolume::array)
      .def_property_readonly("spacing", [](const PyVolume& v) { return tuple3(v.spacing_mm()); })
      .def_property_readonly("origin", [](const PyVolume& v) { return tuple3(v.origin_mm()); })
      .def_property_readonly("direction", [](const PyVolume& v) { return direction_array(v.direction()); })
      .def_property_readonly("orientation", [](const PyVolume& v) { return orientation_code(v.direction()); },
                             "The three-letter code of the nearest axis-aligned orientation, e.g. 'LPS'.")
      .def_property_readonly("dtype", [](const PyVolume& v) { return py::dtype(numpy_name(v.type())); })
      .def_property_readonly("shape", [](const PyVolume& v) { return v.array().attr("shape"); })
      .def_property_readonly("dims", [](const PyVolume& v) {
        const Dims d = v.dims();
        return py::make_tuple(d.x, d.y, d.z);
      })
      .def_property_readonly("axes", &PyVolume::axes)
      .def_property_readonly("copied", &PyVolume::copied)
      .def_property_readonly("value_range", [](PyVolume& v) { return py::make_tuple(v.value_min(), v.value_max()); })
      .def("info", &info_dict)
      .def("modified", &PyVolume::modified);
  m.def("_read", &read_volume_args, py::arg("args"));
  m.def(
      "phantom",
      [](const std::string& name, int size) { return PyVolume::from_owned(make_phantom(name, size)); },
      py::arg("name") = "shepp-logan", py::arg("size") = 256,
      "A built-in volume: shepp-logan (CT-like head, HU), marschner-lobb, sphere; size^3 voxels.");
}

}  // namespace dasray::python
