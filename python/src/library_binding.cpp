// dasray.TransferFunction and the image metrics of `dasray compare` / `dasray metrics`.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include "bindings.h"
#include "dasray/error.h"
#include "dasray/metrics.h"
#include "dasray/transfer_function.h"
#include "metric_names.h"
#include "py_volume.h"

namespace dasray::python {
namespace {

// Points as (value, (r, g, b), opacity) tuples, the JSON file's fields in order.
TransferFunction tf_from_points(const std::vector<py::tuple>& points, const std::string& name) {
  std::vector<TfPoint> out;
  for (const py::tuple& p : points) {
    if (p.size() != 3)
      throw Error(ErrorKind::argument, "transfer function point " + std::to_string(out.size()) +
                                           ": expected (value, (r, g, b), opacity)");
    const auto rgb = p[1].cast<std::vector<double>>();
    if (rgb.size() != 3)
      throw Error(ErrorKind::argument, "transfer function point " + std::to_string(out.size()) +
                                           ": color has " + std::to_string(rgb.size()) + " values, expected 3");
    out.push_back({p[0].cast<double>(),
                   {float(rgb[0]), float(rgb[1]), float(rgb[2]), float(p[2].cast<double>())}});
  }
  return TransferFunction(std::move(out), name);
}

// A uint8 image (H x W gray, H x W x 3 RGB, H x W x 4 RGBA: luma, alpha ignored, as the CLI
// reads PNGs) or a float H x W x 4 premultiplied render in [0, 1].
GrayImage gray_of(const py::array& array, const char* which) {
  const auto shape_error = [&] {
    return Error(ErrorKind::argument, std::string(which) + ": expected an H x W, H x W x 3 or H x W x 4 uint8 image, "
                                                           "or an H x W x 4 float render");
  };
  if (array.ndim() != 2 && array.ndim() != 3) throw shape_error();
  const int h = int(array.shape(0)), w = int(array.shape(1));
  const int channels = array.ndim() == 2 ? 1 : int(array.shape(2));
  if (array.dtype().kind() == 'f') {
    if (channels != 4) throw shape_error();
    const auto f = py::array_t<float, py::array::c_style | py::array::forcecast>::ensure(array);
    ImageF image{w, h, 4, std::vector<float>(f.data(), f.data() + f.size())};
    return to_gray(image);
  }
  if (array.dtype().kind() != 'u' || array.dtype().itemsize() != 1 || (channels != 1 && channels != 3 && channels != 4))
    throw shape_error();
  const auto u = py::array_t<std::uint8_t, py::array::c_style | py::array::forcecast>::ensure(array);
  Image8 image{w, h, channels, std::vector<std::uint8_t>(u.data(), u.data() + u.size())};
  return to_gray(image);
}

py::dict compare_images(const py::array& a, const py::array& b, const std::string& metrics, bool mask) {
  const std::vector<std::string> names = cli::parse_metric_list(metrics);
  const GrayImage ga = gray_of(a, "a"), gb = gray_of(b, "b");
  if (ga.width != gb.width || ga.height != gb.height)
    throw Error(ErrorKind::argument, "a is " + std::to_string(ga.width) + "x" + std::to_string(ga.height) + " but b is " +
                                         std::to_string(gb.width) + "x" + std::to_string(gb.height) +
                                         ": images must have the same size");
  Mask m;
  if (mask) m = foreground_mask(ga, gb);
  py::dict out;
  for (const std::string& name : names) out[name.c_str()] = cli::compare_metric(name, ga, gb, mask ? &m : nullptr);
  return out;
}

py::dict image_metrics(const py::array& a) {
  const GrayImage g = gray_of(a, "image");
  py::dict out;
  for (const std::string& name : cli::no_reference_metric_names()) out[name.c_str()] = cli::no_reference_metric(name, g);
  return out;
}

}  // namespace

void bind_library(py::module_& m) {
  py::class_<TransferFunction>(m, "TransferFunction", py::dynamic_attr())
      .def(py::init(&tf_from_points), py::arg("points"), py::arg("name") = "custom")
      .def_property_readonly("name", &TransferFunction::name)
      .def_property_readonly("points",
                             [](const TransferFunction& tf) {
                               py::list out;
                               for (const TfPoint& p : tf.points())
                                 out.append(py::make_tuple(p.value, py::make_tuple(p.color.r, p.color.g, p.color.b),
                                                           p.color.a));
                               return out;
                             })
      .def("__call__",
           [](const TransferFunction& tf, double value) {
             const Rgba c = tf.evaluate(value);
             return py::make_tuple(c.r, c.g, c.b, c.a);
           })
      .def_property_readonly("first_opaque_value", &TransferFunction::first_opaque_value)
      .def_static("load", [](const std::string& path) { return load_transfer_function(path); }, py::arg("path"))
      .def_static(
          "preset",
          [](const std::string& name, const std::shared_ptr<PyVolume>& volume) {
            if (!volume) return make_preset(name, Volume({1, 1, 1}, ScalarType::int16));
            return make_preset(name, *volume->current());
          },
          py::arg("name"), py::arg("volume") = py::none())
      .def_static("window", &make_window, py::arg("level"), py::arg("width"), py::arg("max_opacity") = 0.08f)
      .def_static("preset_names", &preset_names);
  m.def("compare", &compare_images, py::arg("a"), py::arg("b"), py::arg("metrics") = "all", py::arg("mask") = false,
        "Full-reference metrics of test image b against reference a (the names of `dasray compare`).");
  m.def("metrics", &image_metrics, py::arg("image"), "No-reference metrics of one image (as `dasray metrics`).");
  m.def("metric_names", &cli::all_metric_names);
}

}  // namespace dasray::python
