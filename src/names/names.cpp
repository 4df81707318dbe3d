// The parse/format functions over the name tables in dasray/names.h.
#include "dasray/names.h"

namespace dasray {

RenderMode parse_render_mode(std::string_view name, std::string_view what) {
  return parse_name(kRenderModeNames, name, what);
}
std::string render_mode_name(RenderMode mode) { return std::string(name_of(kRenderModeNames, mode)); }
std::vector<std::string> render_mode_names() { return names_of(kRenderModeNames); }

Filter parse_filter(std::string_view name, std::string_view what) { return parse_name(kFilterNames, name, what); }
std::string filter_name(Filter filter) { return std::string(name_of(kFilterNames, filter)); }
std::vector<std::string> filter_names() { return names_of(kFilterNames); }

DistanceFunction parse_distance_function(std::string_view name) {
  return parse_name(kDistanceFunctionNames, name, "unknown distance function");
}
std::string_view distance_function_name(DistanceFunction fn) { return name_of(kDistanceFunctionNames, fn); }
std::vector<std::string> distance_function_names() { return names_of(kDistanceFunctionNames); }

SliceOrientation parse_slice_orientation(std::string_view name, std::string_view what) {
  return parse_name(kSliceOrientationNames, name, what);
}
std::string slice_orientation_name(SliceOrientation orientation) {
  return std::string(name_of(kSliceOrientationNames, orientation));
}
std::vector<std::string> slice_orientation_names() { return names_of(kSliceOrientationNames); }

SlabMode parse_slab_mode(std::string_view name, std::string_view what) {
  return parse_name(kSlabModeNames, name, what);
}
std::string slab_mode_name(SlabMode mode) { return std::string(name_of(kSlabModeNames, mode)); }
std::vector<std::string> slab_mode_names() { return names_of(kSlabModeNames); }

}  // namespace dasray
