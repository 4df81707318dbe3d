#include "compositor.h"

#include <mpi.h>

#include <algorithm>
#include <chrono>

#include "mpi_util.h"

namespace dasray::mpi {
namespace {

using Clock = std::chrono::steady_clock;

struct Rect {
  int x0 = 0, y0 = 0, x1 = 0, y1 = 0;  // half-open; empty when x1 <= x0 or y1 <= y0
};

// The pixels this rank drew (non-zero alpha; mip's alpha is its intensity).
Rect footprint(const ImageF& im) {
  Rect r{im.width, im.height, 0, 0};
  for (int y = 0; y < im.height; ++y)
    for (int x = 0; x < im.width; ++x)
      if (im.pixels[(std::size_t(y) * im.width + x) * 4 + 3] > 0.0f) {
        r.x0 = std::min(r.x0, x), r.x1 = std::max(r.x1, x + 1);
        r.y0 = std::min(r.y0, y), r.y1 = std::max(r.y1, y + 1);
      }
  if (r.x1 <= r.x0) r = {};
  return r;
}

int stripe_begin(int height, int ranks, int j) { return int(std::int64_t(height) * j / ranks); }

// Rows of stripe j that rect r covers: [*y0, *y1).
void rows_in_stripe(const Rect& r, int height, int ranks, int j, int* y0, int* y1) {
  *y0 = std::max(r.y0, stripe_begin(height, ranks, j));
  *y1 = std::min(r.y1, stripe_begin(height, ranks, j + 1));
  if (*y1 < *y0 || r.x1 <= r.x0) *y1 = *y0;
}

double ms_since(Clock::time_point t) { return std::chrono::duration<double, std::milli>(Clock::now() - t).count(); }

}  // namespace

ImageF composite_direct_send(const ImageF& partial, const std::vector<int>& order, FragmentBlend blend,
                             CompositeStats* stats) {
  const auto start = Clock::now();
  const World w = world();
  const int width = partial.width, height = partial.height;
  const Rect mine = footprint(partial);
  std::vector<Rect> rects(std::size_t(w.size));
  MPI_Allgather(&mine, 4, MPI_INT, rects.data(), 4, MPI_INT, MPI_COMM_WORLD);

  // Pack, for each stripe owner j, the rows of my footprint in its stripe.
  std::vector<int> send_counts(w.size), send_displs(w.size), recv_counts(w.size), recv_displs(w.size);
  std::vector<float> send;
  for (int j = 0; j < w.size; ++j) {
    int y0, y1;
    rows_in_stripe(mine, height, w.size, j, &y0, &y1);
    send_displs[j] = int(send.size());
    for (int y = y0; y < y1; ++y) {
      const float* row = &partial.pixels[(std::size_t(y) * width + mine.x0) * 4];
      send.insert(send.end(), row, row + std::size_t(mine.x1 - mine.x0) * 4);
    }
    send_counts[j] = int(send.size()) - send_displs[j];
    if (j != w.rank) stats->bytes_sent += std::uint64_t(send_counts[j]) * sizeof(float);
  }
  int total = 0;
  for (int i = 0; i < w.size; ++i) {
    int y0, y1;
    rows_in_stripe(rects[i], height, w.size, w.rank, &y0, &y1);
    recv_displs[i] = total;
    recv_counts[i] = (y1 - y0) * (rects[i].x1 - rects[i].x0) * 4;
    total += recv_counts[i];
  }
  std::vector<float> recv(std::size_t(std::max(total, 1)));
  MPI_Alltoallv(send.data(), send_counts.data(), send_displs.data(), MPI_FLOAT, recv.data(), recv_counts.data(),
                recv_displs.data(), MPI_FLOAT, MPI_COMM_WORLD);

  // Blend my stripe's fragments front to back.
  const int s0 = stripe_begin(height, w.size, w.rank), s1 = stripe_begin(height, w.size, w.rank + 1);
  std::vector<float> stripe(std::size_t(s1 - s0) * width * 4, 0.0f);
  for (int i : order) {
    int y0, y1;
    rows_in_stripe(rects[i], height, w.size, w.rank, &y0, &y1);
    const int cols = rects[i].x1 - rects[i].x0;
    const float* src = recv.data() + recv_displs[i];
    for (int y = y0; y < y1; ++y, src += std::size_t(cols) * 4)
      blend_behind(&stripe[(std::size_t(y - s0) * width + rects[i].x0) * 4], src, std::size_t(cols), blend);
  }

  // Gather the stripes on rank 0.
  std::vector<int> counts(w.size), displs(w.size);
  for (int j = 0; j < w.size; ++j) {
    displs[j] = stripe_begin(height, w.size, j) * width * 4;
    counts[j] = (stripe_begin(height, w.size, j + 1) - stripe_begin(height, w.size, j)) * width * 4;
  }
  ImageF out;
  if (w.rank == 0) out = {width, height, 4, std::vector<float>(std::size_t(width) * height * 4)};
  else stats->bytes_sent += stripe.size() * sizeof(float);
  MPI_Gatherv(stripe.data(), int(stripe.size()), MPI_FLOAT, w.rank == 0 ? out.pixels.data() : nullptr, counts.data(),
              displs.data(), MPI_FLOAT, 0, MPI_COMM_WORLD);
  stats->ms = ms_since(start);
  return out;
}

namespace {
// inout = in (in front) over inout; MPI passes the lower-ranked operand as `in`.
void over_op(void* in, void* inout, int* len, MPI_Datatype*) {
  blend_behind(static_cast<float*>(in), static_cast<const float*>(inout), std::size_t(*len), FragmentBlend::over);
  std::copy(static_cast<float*>(in), static_cast<float*>(in) + std::size_t(*len) * 4, static_cast<float*>(inout));
}
}  // namespace

ImageF composite_oracle(const ImageF& partial, const std::vector<int>& order, FragmentBlend blend,
                        CompositeStats* stats) {
  const auto start = Clock::now();
  const World w = world();
  int key = 0;
  for (std::size_t i = 0; i < order.size(); ++i)
    if (order[i] == w.rank) key = int(i);
  MPI_Comm ordered;
  MPI_Comm_split(MPI_COMM_WORLD, 0, key, &ordered);
  MPI_Datatype rgba;
  MPI_Type_contiguous(4, MPI_FLOAT, &rgba);
  MPI_Type_commit(&rgba);
  MPI_Op op;
  MPI_Op_create(over_op, 0, &op);
  const int pixels = partial.width * partial.height;
  std::vector<float> mine = partial.pixels, result(mine.size());
  if (blend == FragmentBlend::max)
    MPI_Allreduce(mine.data(), result.data(), pixels * 4, MPI_FLOAT, MPI_MAX, ordered);
  else
    MPI_Allreduce(mine.data(), result.data(), pixels, rgba, op, ordered);
  stats->bytes_sent += mine.size() * sizeof(float);
  MPI_Op_free(&op);
  MPI_Type_free(&rgba);
  MPI_Comm_free(&ordered);
  stats->ms = ms_since(start);
  ImageF out;
  if (w.rank == 0) out = {partial.width, partial.height, 4, std::move(result)};
  return out;
}

}  // namespace dasray::mpi
