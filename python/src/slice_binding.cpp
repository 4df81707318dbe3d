// dasray.reslice: the library's slices (MPR) and thick slabs, with the GIL released; the plane
// is chosen as `dasray slice` chooses it (cmd_slice.cpp), and the values come back as numpy.
#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <cmath>
#include <string>
#include <vector>

#include "bindings.h"
#include "dasray/error.h"
#include "dasray/names.h"
#include "dasray/reslice.h"
#include "py_volume.h"

namespace dasray::python {
namespace {

py::tuple tuple3(Vec3 v) { return py::make_tuple(v.x, v.y, v.z); }

py::dict reslice_volume(PyVolume& volume, const std::string& plane_name, py::object position, py::object index,
                        py::object normal, double pixel_mm, double slab_mm, const std::string& slab_mode,
                        const std::string& filter) {
  if (!position.is_none() && !index.is_none()) throw Error(ErrorKind::argument, "reslice: give position or index, not both");
  const SliceOrientation orientation = parse_slice_orientation(plane_name, "plane");
  Vec3 n{0, 0, 1};
  if (!normal.is_none()) {
    if (orientation != SliceOrientation::oblique) throw Error(ErrorKind::argument, "normal applies to plane='oblique' only");
    const auto v = normal.cast<std::vector<double>>();
    if (v.size() != 3) throw Error(ErrorKind::argument, "normal: expected (nx, ny, nz)");
    n = {v[0], v[1], v[2]};
  }
  const double position_mm = position.is_none() ? NAN : position.cast<double>();
  const bool has_index = !index.is_none();
  const std::int64_t index_k = has_index ? index.cast<std::int64_t>() : 0;
  ResliceParams params;
  params.pixel_mm = pixel_mm;
  params.slab_mm = slab_mm;
  params.slab_mode = parse_slab_mode(slab_mode, "slab_mode");
  params.filter = parse_filter(filter, "filter");
  SliceImage slice;
  double at = 0;
  Vec3 plane_normal;
  {
    py::gil_scoped_release release;
    const std::shared_ptr<const Volume> current = volume.current();
    const Volume& v = *current;
    SlicePlane plane = make_plane(orientation, 0.0, n);
    at = has_index ? plane_position_of_index(v, plane, index_k)
         : std::isnan(position_mm) ? plane_position_of_centre(v, plane)
                                   : position_mm;
    plane = make_plane(orientation, at, n);
    plane_normal = plane.normal();
    slice = reslice(v, plane, params);
  }
  py::array_t<float> values({slice.height, slice.width});
  std::copy(slice.values.begin(), slice.values.end(), values.mutable_data());
  py::dict out;
  out["values"] = values;
  out["position_mm"] = at;
  out["pixel_mm"] = slice.pixel_mm;
  out["origin"] = tuple3(slice.origin_mm);
  out["right"] = tuple3(slice.right);
  out["down"] = tuple3(slice.down);
  out["normal"] = tuple3(plane_normal);
  out["slab_planes"] = slice.slab_planes;
  return out;
}

// The CLI's grey mapping (reslice.h's window_level), so Slice.grey() equals `dasray slice`'s PNG.
py::array_t<std::uint8_t> grey_of(const py::array_t<float, py::array::c_style | py::array::forcecast>& values,
                                  double window, double level) {
  if (values.ndim() != 2) throw Error(ErrorKind::argument, "slice values: expected a 2-D array");
  SliceImage slice;
  slice.height = int(values.shape(0));
  slice.width = int(values.shape(1));
  slice.values.assign(values.data(), values.data() + values.size());
  const Image8 grey = window_level(slice, window, level);
  py::array_t<std::uint8_t> out({slice.height, slice.width});
  std::copy(grey.pixels.begin(), grey.pixels.end(), out.mutable_data());
  return out;
}

}  // namespace

void bind_slice(py::module_& m) {
  m.def("_window_level", &grey_of, py::arg("values"), py::arg("window"), py::arg("level"));
  m.def("_reslice", &reslice_volume, py::arg("volume"), py::arg("plane"), py::arg("position"), py::arg("index"),
        py::arg("normal"), py::arg("pixel_mm"), py::arg("slab_mm"), py::arg("slab_mode"), py::arg("filter"));
}

}  // namespace dasray::python
