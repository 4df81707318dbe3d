// Smooth per-label surfaces: for each drawn label, the indicator (label == L) blurred by a
// Gaussian of about a voxel and quantised to 0..255 over the label's padded bounding box.
// Its 0.5 level is a smooth surface through the raw labels' staircase (normals come from its
// gradient, so the shading shows no voxel terraces), and it stays on the boundary where the
// boundary is flat: a blurred step is 0.5 exactly on the step.
#include <algorithm>
#include <cmath>

#include "dasray/error.h"
#include "dasray/label_map.h"
#include "util/parallel.h"

namespace dasray {
namespace {

struct LabelExtent {
  std::int64_t lo[3] = {INT64_MAX, INT64_MAX, INT64_MAX}, hi[3] = {-1, -1, -1};
  std::int64_t voxels = 0;
};

std::vector<float> gaussian_kernel(double sigma) {
  const int radius = std::max(1, int(std::ceil(3 * sigma)));
  std::vector<float> w(2 * radius + 1);
  double sum = 0;
  for (int i = -radius; i <= radius; ++i) sum += w[i + radius] = float(std::exp(-0.5 * i * i / (sigma * sigma)));
  for (float& x : w) x = float(x / sum);
  return w;
}

// Convolves `f` (dims n, x fastest) along `axis` with `w`, clamping at the box's faces.
void blur_axis(std::vector<float>& f, const std::int64_t n[3], int axis, const std::vector<float>& w) {
  const int radius = int(w.size() / 2);
  const std::int64_t stride = axis == 0 ? 1 : axis == 1 ? n[0] : n[0] * n[1];
  const std::int64_t len = n[axis];
  // Lines along `axis`, indexed by the other two coordinates.
  const int a = axis == 0 ? 1 : 0, b = axis == 2 ? 1 : 2;
  const std::int64_t stride_a = a == 0 ? 1 : n[0], stride_b = b == 1 ? n[0] : n[0] * n[1];
  parallel_for_each(std::int64_t(0), n[b], [&](std::int64_t jb) {
    std::vector<float> line(static_cast<std::size_t>(len));
    for (std::int64_t ja = 0; ja < n[a]; ++ja) {
      float* p = f.data() + ja * stride_a + jb * stride_b;
      for (std::int64_t i = 0; i < len; ++i) line[std::size_t(i)] = p[i * stride];
      for (std::int64_t i = 0; i < len; ++i) {
        float s = 0;
        for (int t = -radius; t <= radius; ++t) {
          const std::int64_t q = std::clamp<std::int64_t>(i + t, 0, len - 1);
          s += w[std::size_t(t + radius)] * line[std::size_t(q)];
        }
        p[i * stride] = s;
      }
    }
  });
}

std::vector<std::uint16_t> label_values(const Volume& labels) {
  check_label_values(labels, "labels");
  std::vector<std::uint16_t> out(std::size_t(labels.dims().voxel_count()));
  visit_scalar(labels.type(), [&](auto tag) {
    using T = decltype(tag);
    const T* v = labels.data<T>();
    for (std::size_t i = 0; i < out.size(); ++i) out[i] = static_cast<std::uint16_t>(v[i]);
  });
  return out;
}

}  // namespace

LabelScene::LabelScene(const Volume& labels, const LabelColors& colors, const LabelSurfaceParams& params) {
  if (!(params.smoothing_voxels >= 0.25 && params.smoothing_voxels <= 8))
    throw Error(ErrorKind::argument, "label smoothing " + std::to_string(params.smoothing_voxels) +
                                         ": expected 0.25..8 voxels");
  dims_ = labels.dims();
  const std::vector<std::uint16_t> values = label_values(labels);
  std::vector<LabelExtent> extents(65536);
  std::size_t n = 0;
  for (std::int64_t k = 0; k < dims_.z; ++k)
    for (std::int64_t j = 0; j < dims_.y; ++j)
      for (std::int64_t i = 0; i < dims_.x; ++i, ++n) {
        LabelExtent& e = extents[values[n]];
        const std::int64_t c[3] = {i, j, k};
        for (int a = 0; a < 3; ++a) e.lo[a] = std::min(e.lo[a], c[a]), e.hi[a] = std::max(e.hi[a], c[a]);
        ++e.voxels;
      }
  const std::vector<float> kernel = gaussian_kernel(params.smoothing_voxels);
  const std::int64_t pad = std::int64_t(kernel.size() / 2) + 1;
  const std::int64_t dim[3] = {dims_.x, dims_.y, dims_.z};
  for (int label = 1; label < 65536; ++label) {
    const LabelExtent& e = extents[std::size_t(label)];
    const LabelStyle style = colors.style(label);
    if (e.voxels == 0 || !style.visible || !(style.opacity > 0)) continue;
    if (int(surfaces_.size()) == kMaxSurfaces)
      throw Error(ErrorKind::unsupported, "labels: more than " + std::to_string(kMaxSurfaces) +
                                              " drawn labels (hide some in the colour table)");
    LabelSurface s;
    s.style = style;
    s.voxels = e.voxels;
    std::int64_t box[3];
    for (int a = 0; a < 3; ++a) {
      s.lo[a] = std::max<std::int64_t>(0, e.lo[a] - pad);
      box[a] = std::min(dim[a] - 1, e.hi[a] + pad) - s.lo[a] + 1;
    }
    std::vector<float> f(std::size_t(box[0] * box[1] * box[2]));
    std::size_t m = 0;
    for (std::int64_t k = 0; k < box[2]; ++k)
      for (std::int64_t j = 0; j < box[1]; ++j)
        for (std::int64_t i = 0; i < box[0]; ++i, ++m)
          f[m] = values[std::size_t(labels.index(i + s.lo[0], j + s.lo[1], k + s.lo[2]))] == label ? 1.0f : 0.0f;
    for (int a = 0; a < 3; ++a)
      if (box[a] > 1) blur_axis(f, box, a, kernel);
    s.indicator = Volume({box[0], box[1], box[2]}, ScalarType::uint8);
    std::uint8_t* q = s.indicator.data<std::uint8_t>();
    for (std::size_t i = 0; i < f.size(); ++i) q[i] = static_cast<std::uint8_t>(std::lround(std::clamp(f[i], 0.0f, 1.0f) * 255));
    s.indicator.update_range();
    surfaces_.push_back(std::move(s));
  }
}

}  // namespace dasray
