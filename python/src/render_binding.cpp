// dasray.render: `dasray render`'s options (parsed by the CLI's own definition), the volume's
// cached gradient table and macrocell grid, the GIL released while the library renders, and
// Ctrl-C turned into the library's cancel flag.
#include <signal.h>

#include <pybind11/numpy.h>
#include <pybind11/stl.h>

#include <csignal>

#include <atomic>
#include <cmath>
#include <exception>
#include <optional>

#include "bindings.h"
#include "dasray/first_picture.h"
#include "dasray/image.h"
#include "dasray/label_map.h"
#include "dasray/render.h"
#include "py_volume.h"
#include "render_request.h"
#include "render_settings.h"

namespace dasray::python {
namespace {

struct Rendering {
  ImageF image;  // premultiplied RGBA
  std::vector<float> depth_mm;
  RenderStats stats;
  std::string mode, tf_name;
  std::vector<std::string> notes;  // what the defaults chose, as `dasray render` prints them
  bool empty = false;              // nothing was composited
  double step_voxels = 0;
  Dims dims{};
};

// Ctrl-C while the library renders: Python's own SIGINT handler only records the signal (the
// interpreter acts on it when it next runs bytecode), so during a render on the main thread a
// handler of ours also sets the library's cancel flag, read once per tile, and then calls
// Python's, whose KeyboardInterrupt PyErr_CheckSignals raises once the render has returned.
// Only the main thread receives Python's signals; other threads render without it.
std::atomic<std::atomic<bool>*> g_cancel{nullptr};
struct sigaction g_python_sigint {};

extern "C" void cancel_on_sigint(int signal_number) {
  const auto previous = g_python_sigint.sa_handler;
  if (previous == SIG_IGN) return;
  if (std::atomic<bool>* cancel = g_cancel.load()) cancel->store(true);
  if (previous == SIG_DFL) {
    sigaction(signal_number, &g_python_sigint, nullptr);
    raise(signal_number);
  } else if ((g_python_sigint.sa_flags & SA_SIGINFO) == 0) {
    previous(signal_number);
  }
}

bool on_main_thread() {
  static const unsigned long main_ident =
      py::module_::import("threading").attr("main_thread")().attr("ident").cast<unsigned long>();
  return PyThread_get_thread_ident() == main_ident;
}

// Runs `work` with the GIL released (on this thread: no hand-over to wait for), turning
// Ctrl-C into `cancel` on the main thread, then raises what Python's handler raised.
template <class Work>
void run_interruptible(Work&& work, std::atomic<bool>& cancel) {
  const bool main = on_main_thread();
  if (main) {
    sigaction(SIGINT, nullptr, &g_python_sigint);
    struct sigaction ours {};
    ours.sa_handler = cancel_on_sigint;
    sigemptyset(&ours.sa_mask);
    g_cancel = &cancel;
    sigaction(SIGINT, &ours, nullptr);
  }
  std::exception_ptr error;
  {
    py::gil_scoped_release release;
    try {
      work();
    } catch (...) {
      error = std::current_exception();
    }
  }
  if (main) {
    sigaction(SIGINT, &g_python_sigint, nullptr);
    g_cancel = nullptr;
    if (PyErr_CheckSignals() != 0) throw py::error_already_set();
  }
  if (error) std::rethrow_exception(error);
}

// A label map to draw with the scan (include/dasray/label_map.h): the labels volume on any grid
// in the same patient space, an optional colour table file, labels alone or fused.
struct LabelRequest {
  std::shared_ptr<PyVolume> labels;
  std::optional<std::string> colors;
  bool only = false;
  double smoothing_voxels = 1.0;
};

Rendering render_volume(const std::shared_ptr<PyVolume>& volume, std::vector<std::string> args,
                        std::optional<TransferFunction> tf, const LabelRequest& label_request) {
  cli::RenderRequest request = cli::parse_render_request(std::move(args));
  RenderParams& params = request.params;
  if (params.crop) params.crop = volume->to_storage(*params.crop);
  std::atomic<bool> cancel{false};
  params.cancel = &cancel;
  Rendering out;
  run_interruptible(
      [&] {
        const PreparedVolume prepared = volume->prepared();
        // The CLI's own decisions (preset, first picture, framing), so both make the same picture.
        cli::RenderDecision decision = request.decide(params, prepared, nullptr, &out.notes);
        std::shared_ptr<const LabelScene> labels;
        if (label_request.labels) {
          // The colour table is read each time (a user may have edited it): the scene is
          // rebuilt only when the styles in it changed.
          labels = label_request.labels->label_scene(
              volume->current(), label_request.colors ? read_label_colors(*label_request.colors) : LabelColors{},
              label_request.smoothing_voxels);
          decision.params.labels = labels.get();
        } else if (label_request.only) {
          throw Error(ErrorKind::argument, "labels_only needs labels");
        }
        const TransferFunction chosen = label_request.only ? transparent_transfer_function() : tf ? *tf : decision.tf;
        RenderResult result = render(prepared.with_gradients(decision.smooth_gradients), chosen, decision.params);
        decision.params.labels = nullptr;  // the scene dies with this scope
        params = decision.params;
        out.image = std::move(result.image);
        out.depth_mm = std::move(result.depth_mm);
        out.stats = result.stats;
        out.empty = image_is_empty(result.image);
        out.tf_name = chosen.name();
        out.dims = prepared.volume().dims();
      },
      cancel);
  out.mode = cli::render_mode_name(params.mode);
  out.step_voxels = params.step_voxels;
  if (volume->swapped()) out.dims = {out.dims.z, out.dims.y, out.dims.x};
  return out;
}

// Straight (not premultiplied) 8-bit RGBA, as PIL and matplotlib expect.
py::array_t<std::uint8_t> straight_rgba8(const ImageF& image) {
  py::array_t<std::uint8_t> out({image.height, image.width, 4});
  std::uint8_t* q = out.mutable_data();
  const std::size_t n = std::size_t(image.width) * image.height;
  const auto to8 = [](float v) {
    v = v < 0.0f ? 0.0f : (v > 1.0f ? 1.0f : v);
    return static_cast<std::uint8_t>(std::lround(v * 255.0f));
  };
  for (std::size_t i = 0; i < n; ++i) {
    const float* p = &image.pixels[4 * i];
    const float a = p[3];
    for (int c = 0; c < 3; ++c) q[4 * i + c] = a > 0 ? to8(p[c] / a) : 0;
    q[4 * i + 3] = to8(a);
  }
  return out;
}

py::array_t<std::uint8_t> rgb8(const ImageF& image) {
  const Image8 rgb = to_rgb8(image);
  py::array_t<std::uint8_t> out({rgb.height, rgb.width, 3});
  std::copy(rgb.pixels.begin(), rgb.pixels.end(), out.mutable_data());
  return out;
}

py::array_t<float> premultiplied(const ImageF& image) {
  py::array_t<float> out({image.height, image.width, 4});
  std::copy(image.pixels.begin(), image.pixels.end(), out.mutable_data());
  return out;
}

py::object depth(const Rendering& r) {
  if (r.depth_mm.empty()) return py::none();
  py::array_t<float> out({r.image.height, r.image.width});
  std::copy(r.depth_mm.begin(), r.depth_mm.end(), out.mutable_data());
  return out;
}

// The keys of `dasray render --json` (load is 0 and output None: nothing was read or written).
py::dict stats_dict(const Rendering& r) {
  nlohmann::json j = cli::render_counters_json(r.stats);
  j["mode"] = r.mode;
  j["step"] = r.step_voxels;
  j["transfer_function"] = r.tf_name;
  j["dims"] = {r.dims.x, r.dims.y, r.dims.z};
  j["output"] = nullptr;
  j["times_ms"] = cli::stage_times_json(r.stats.times);
  j["times_ms"]["load"] = 0.0;
  j["notes"] = r.notes;
  j["empty"] = r.empty;
  return py::module_::import("json").attr("loads")(j.dump());
}

}  // namespace

void bind_render(py::module_& m) {
  py::class_<Rendering>(m, "Rendering")
      .def_property_readonly("rgba", [](const Rendering& r) { return straight_rgba8(r.image); })
      .def_property_readonly("rgb", [](const Rendering& r) { return rgb8(r.image); })
      .def_property_readonly("premultiplied", [](const Rendering& r) { return premultiplied(r.image); })
      .def_property_readonly("depth", &depth)
      .def_property_readonly("stats", &stats_dict)
      .def_property_readonly("width", [](const Rendering& r) { return r.image.width; })
      .def_property_readonly("height", [](const Rendering& r) { return r.image.height; });
  m.def(
      "_render",
      [](const std::shared_ptr<PyVolume>& volume, std::vector<std::string> args, std::optional<TransferFunction> tf,
         std::shared_ptr<PyVolume> labels, std::optional<std::string> label_colors, bool labels_only,
         double label_smoothing) {
        return render_volume(volume, std::move(args), std::move(tf),
                             LabelRequest{std::move(labels), std::move(label_colors), labels_only, label_smoothing});
      },
      py::arg("volume"), py::arg("args"), py::arg("tf") = py::none(), py::arg("labels") = py::none(),
      py::arg("label_colors") = py::none(), py::arg("labels_only") = false, py::arg("label_smoothing") = 1.0);
  m.def("_render_options", [] {
    py::list out;
    for (const cli::RenderOptionInfo& info : cli::render_option_infos())
      out.append(py::make_tuple(info.name, info.is_flag, info.description));
    return out;
  });
}

}  // namespace dasray::python
