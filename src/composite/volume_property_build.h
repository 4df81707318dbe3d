#pragma once
// What both Slicer preset readers (presets.xml, volume-property JSON) do once they have the
// numbers: Slicer's x repair, the colour/opacity merge, and the blend mode.
#include <functional>
#include <string>
#include <vector>

#include "dasray/volume_property.h"

namespace dasray {

// Flat node lists as Slicer stores them: opacity (x, a)..., colour (x, r, g, b)..., gradient
// opacity (|g|, a)....
struct PropertyNodes {
  std::vector<double> opacity, color, gradient;
};

// Throws, naming the attribute; never returns.
using PropertyFail = std::function<void(const char* attribute, const std::string& why)>;

// Slicer's NodesFromString repair: each node's x becomes max(x, previous), raised to the next
// double when equal. Returns whether anything changed.
bool raise_repeated_x(std::vector<double>* nodes, int stride);

// p->tf from the nodes: colour and opacity merged on the union of their x values (exact for
// piecewise-linear functions), the gradient opacity attached; values outside [0, 1] fail.
void set_transfer_functions(VolumeProperty* p, const PropertyNodes& nodes, const PropertyFail& fail);

// A preset named "...MIP" renders as MIP, windowed over its opacity ramp.
void set_blend_mode(VolumeProperty* p);

}  // namespace dasray
