// The k-d split of a voxel grid into bricks, balanced by a per-macrocell cost.
#include <algorithm>
#include <cmath>
#include <string>

#include "dasray/brick.h"
#include "dasray/error.h"

namespace dasray {
namespace {

std::int64_t dim(Dims d, int axis) { return axis == 0 ? d.x : (axis == 1 ? d.y : d.z); }

// Cost of each voxel slab of `box` across `axis` (slab i is voxels with coordinate lo + i).
// Cells are uniform inside, so a slab gets the cell's cost times its share of the cell.
std::vector<double> slab_costs(const CostGrid& g, const VoxelBox& box, int axis) {
  const int cells[3] = {g.cells_x, g.cells_y, g.cells_z};
  const int a1 = (axis + 1) % 3, a2 = (axis + 2) % 3;
  std::vector<double> per_cell_row(std::size_t(cells[axis]), 0.0);
  // Sum over the other two axes of each cell's cost times the box's overlap with it.
  auto overlap = [&](int a, int c) {
    const std::int64_t c0 = std::int64_t(c) * g.cell, c1 = std::min(c0 + g.cell, dim(g.dims, a));
    const std::int64_t o = std::min(c1, box.hi[a]) - std::max(c0, box.lo[a]);
    return o > 0 ? double(o) / double(c1 - c0) : 0.0;
  };
  for (int c2 = int(box.lo[a2] / g.cell); c2 <= int((box.hi[a2] - 1) / g.cell) && c2 < cells[a2]; ++c2)
    for (int c1 = int(box.lo[a1] / g.cell); c1 <= int((box.hi[a1] - 1) / g.cell) && c1 < cells[a1]; ++c1) {
      const double w = overlap(a1, c1) * overlap(a2, c2);
      for (int c = 0; c < cells[axis]; ++c) {
        int idx[3];
        idx[axis] = c;
        idx[a1] = c1;
        idx[a2] = c2;
        per_cell_row[c] += w * g.cost[std::size_t(idx[0]) + std::size_t(g.cells_x) * (idx[1] + std::size_t(g.cells_y) * idx[2])];
      }
    }
  std::vector<double> slabs(std::size_t(std::max<std::int64_t>(box.extent(axis), 0)));
  for (std::size_t i = 0; i < slabs.size(); ++i) {
    const std::int64_t v = box.lo[axis] + std::int64_t(i);
    const int c = int(v / g.cell);
    const std::int64_t c0 = std::int64_t(c) * g.cell, c1 = std::min(c0 + g.cell, dim(g.dims, axis));
    slabs[i] = per_cell_row[c] / double(c1 - c0);
  }
  return slabs;
}

void split_node(const CostGrid& g, KdTree* tree, int node, const VoxelBox& box, int first_leaf, int count) {
  tree->nodes[node].first_leaf = first_leaf;
  tree->nodes[node].leaf_count = count;
  if (count == 1) {
    tree->leaves[first_leaf] = box;
    return;
  }
  int axis = 0;
  for (int a = 1; a < 3; ++a)
    if (box.extent(a) > box.extent(axis)) axis = a;
  const int left_count = count / 2;
  // The plane where the cost to the left reaches left_count / count of the box's cost; with
  // no cost at all, the voxel count decides.
  const std::vector<double> slabs = slab_costs(g, box, axis);
  double total = 0;
  for (double c : slabs) total += c;
  const double target = double(left_count) / double(count);
  std::int64_t split = box.lo[axis];
  if (total > 0) {
    double sum = 0;
    std::int64_t best = box.lo[axis];
    double best_error = INFINITY;
    for (std::size_t i = 0; i <= slabs.size(); ++i) {
      const double error = std::fabs(sum / total - target);
      if (error < best_error) best_error = error, best = box.lo[axis] + std::int64_t(i);
      if (i < slabs.size()) sum += slabs[i];
    }
    split = best;
  } else {
    split = box.lo[axis] + std::int64_t(std::llround(double(box.extent(axis)) * target));
  }
  split = std::clamp(split, box.lo[axis], std::max(box.lo[axis], box.hi[axis]));
  VoxelBox left = box, right = box;
  left.hi[axis] = split;
  right.lo[axis] = split;
  const int l = int(tree->nodes.size()), r = l + 1;
  tree->nodes.resize(tree->nodes.size() + 2);
  tree->nodes[node].axis = axis;
  tree->nodes[node].split = split;
  tree->nodes[node].left = l;
  tree->nodes[node].right = r;
  split_node(g, tree, l, left, first_leaf, left_count);
  split_node(g, tree, r, right, first_leaf + left_count, count - left_count);
}

void order_node(const KdTree& t, int node, Vec3 eye, bool ortho, Vec3 view, std::vector<int>* out) {
  const KdNode& n = t.nodes[node];
  if (n.axis < 0) return out->push_back(n.first_leaf);
  // The face between the children lies at split - 0.5 in index space.
  const double plane = double(n.split) - 0.5;
  const bool left_first = ortho ? view[n.axis] >= 0 : eye[n.axis] < plane;
  order_node(t, left_first ? n.left : n.right, eye, ortho, view, out);
  order_node(t, left_first ? n.right : n.left, eye, ortho, view, out);
}

}  // namespace

int brick_apron(double step_voxels, bool iso_mode) {
  return 2 + (iso_mode ? int(std::ceil(step_voxels)) : 0);
}

VoxelBox grow_box(const VoxelBox& owned, int apron, Dims dims) {
  VoxelBox b = owned;
  for (int a = 0; a < 3; ++a) {
    b.lo[a] = std::max<std::int64_t>(0, owned.lo[a] - apron);
    b.hi[a] = std::min<std::int64_t>(dim(dims, a), owned.hi[a] + apron);
  }
  return b;
}

CostGrid uniform_cost(Dims dims) {
  CostGrid g;
  g.dims = dims;
  g.cells_x = int((dims.x + g.cell - 1) / g.cell);
  g.cells_y = int((dims.y + g.cell - 1) / g.cell);
  g.cells_z = int((dims.z + g.cell - 1) / g.cell);
  g.cost.assign(std::size_t(g.cells_x) * g.cells_y * g.cells_z, 0.0);
  for (int cz = 0; cz < g.cells_z; ++cz)
    for (int cy = 0; cy < g.cells_y; ++cy)
      for (int cx = 0; cx < g.cells_x; ++cx) {
        const auto ext = [&](int c, std::int64_t n) { return double(std::min<std::int64_t>(g.cell, n - std::int64_t(c) * g.cell)); };
        g.cost[std::size_t(cx) + std::size_t(g.cells_x) * (cy + std::size_t(g.cells_y) * cz)] =
            ext(cx, dims.x) * ext(cy, dims.y) * ext(cz, dims.z);
      }
  return g;
}

KdTree kd_split(const CostGrid& cost, int count) {
  if (count < 1 || count > 65536)
    throw Error(ErrorKind::argument, "brick count " + std::to_string(count) + ": expected 1..65536");
  const Dims d = cost.dims;
  if (d.x <= 0 || d.y <= 0 || d.z <= 0 || cost.cell <= 0 ||
      cost.cost.size() != std::size_t(cost.cells_x) * cost.cells_y * cost.cells_z ||
      cost.cells_x != int((d.x + cost.cell - 1) / cost.cell) || cost.cells_y != int((d.y + cost.cell - 1) / cost.cell) ||
      cost.cells_z != int((d.z + cost.cell - 1) / cost.cell))
    throw Error(ErrorKind::argument, "cost grid: cells do not match its voxel dims");
  KdTree tree;
  tree.dims = d;
  tree.nodes.reserve(std::size_t(2 * count));
  tree.nodes.resize(1);
  tree.leaves.resize(std::size_t(count));
  split_node(cost, &tree, 0, VoxelBox{{0, 0, 0}, {d.x, d.y, d.z}}, 0, count);
  return tree;
}

std::vector<int> visibility_order(const KdTree& tree, Vec3 eye_index, bool orthographic, Vec3 view_index) {
  std::vector<int> order;
  order.reserve(tree.leaves.size());
  if (!tree.nodes.empty()) order_node(tree, 0, eye_index, orthographic, view_index, &order);
  return order;
}

}  // namespace dasray
