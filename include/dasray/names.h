#pragma once
// One name table per enum that users spell (render modes, filters, distance functions, slice
// orientations, slab modes), as yocto keeps `*_names` beside each enum. The command line, bench
// specs, the viewer's protocol and /api/info all read these tables, so each name is written once.
// parse_* throws argument naming `what`, the text found and the valid names; *_name returns the
// table's spelling; *_names lists them in table order.
#include <array>
#include <string>
#include <string_view>
#include <vector>

#include "dasray/distance_function.h"
#include "dasray/error.h"
#include "dasray/render.h"
#include "dasray/reslice.h"
#include "dasray/sampling.h"

namespace dasray {

template <class Enum>
struct NamedValue {
  std::string_view name;
  Enum value;
};

// Every RenderMode, in the order --help and the viewer list them.
inline constexpr std::array<NamedValue<RenderMode>, 8> kRenderModeNames{{{"fixed", RenderMode::fixed},
                                                                         {"mip", RenderMode::mip},
                                                                         {"iso", RenderMode::iso},
                                                                         {"das", RenderMode::das},
                                                                         {"das-iso", RenderMode::das_iso},
                                                                         {"minip", RenderMode::minip},
                                                                         {"aip", RenderMode::aip},
                                                                         {"additive", RenderMode::additive}}};
inline constexpr std::array<NamedValue<Filter>, 3> kFilterNames{
    {{"trilinear", Filter::trilinear}, {"nearest", Filter::nearest}, {"cubic", Filter::cubic}}};
inline constexpr std::array<NamedValue<DistanceFunction>, 6> kDistanceFunctionNames{
    {{"none", DistanceFunction::none},
     {"step", DistanceFunction::step},
     {"f1", DistanceFunction::f1},
     {"f2", DistanceFunction::f2},
     {"f3", DistanceFunction::f3},
     {"f4", DistanceFunction::f4}}};
inline constexpr std::array<NamedValue<SliceOrientation>, 4> kSliceOrientationNames{
    {{"axial", SliceOrientation::axial},
     {"coronal", SliceOrientation::coronal},
     {"sagittal", SliceOrientation::sagittal},
     {"oblique", SliceOrientation::oblique}}};
inline constexpr std::array<NamedValue<SlabMode>, 3> kSlabModeNames{
    {{"mip", SlabMode::mip}, {"minip", SlabMode::minip}, {"mean", SlabMode::mean}}};

// The names of `table`, in order.
template <class Enum, std::size_t N>
std::vector<std::string> names_of(const std::array<NamedValue<Enum>, N>& table) {
  std::vector<std::string> names;
  for (const NamedValue<Enum>& entry : table) names.emplace_back(entry.name);
  return names;
}

// "a, b, c": the names of `table` for a message.
template <class Enum, std::size_t N>
std::string names_list(const std::array<NamedValue<Enum>, N>& table) {
  std::string list;
  for (const NamedValue<Enum>& entry : table) list += (list.empty() ? "" : ", ") + std::string(entry.name);
  return list;
}

// The value called `name`; throws argument "WHAT 'NAME': expected one of a, b, c".
template <class Enum, std::size_t N>
Enum parse_name(const std::array<NamedValue<Enum>, N>& table, std::string_view name, std::string_view what) {
  for (const NamedValue<Enum>& entry : table)
    if (entry.name == name) return entry.value;
  throw Error(ErrorKind::argument,
              std::string(what) + " '" + std::string(name) + "': expected one of " + names_list(table));
}

// The spelling of `value`; every enumerator is in its table (names_test checks it), so a miss
// is a programming error: checked in debug builds, "unknown" in release.
template <class Enum, std::size_t N>
std::string_view name_of(const std::array<NamedValue<Enum>, N>& table, Enum value) {
  for (const NamedValue<Enum>& entry : table)
    if (entry.value == value) return entry.name;
  DASRAY_DCHECK(!"enum value missing from its name table");
  return "unknown";
}

RenderMode parse_render_mode(std::string_view name, std::string_view what = "mode");
std::string render_mode_name(RenderMode mode);
std::vector<std::string> render_mode_names();

Filter parse_filter(std::string_view name, std::string_view what = "filter");
std::string filter_name(Filter filter);
std::vector<std::string> filter_names();

// distance_function.h declares parse_distance_function ("unknown distance function 'NAME':
// expected one of ...") and distance_function_name; names.cpp defines them over the table.
std::vector<std::string> distance_function_names();

SliceOrientation parse_slice_orientation(std::string_view name, std::string_view what = "plane");
std::string slice_orientation_name(SliceOrientation orientation);
std::vector<std::string> slice_orientation_names();

SlabMode parse_slab_mode(std::string_view name, std::string_view what = "slab mode");
std::string slab_mode_name(SlabMode mode);
std::vector<std::string> slab_mode_names();

}  // namespace dasray
