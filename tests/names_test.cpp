// The name tables (dasray/names.h, dasray/view_presets.h): every entry round-trips through its
// parse and format functions, the tables cover their enums once each, and unknown names are
// refused with the valid ones listed.
#include <gtest/gtest.h>

#include <set>
#include <string>

#include "dasray/names.h"
#include "dasray/view_presets.h"
#include "error_support.h"

namespace dasray {
namespace {

// Each enumerator 0..N-1 appears exactly once and each name once.
template <class Enum, std::size_t N>
void expect_covers_enum(const std::array<NamedValue<Enum>, N>& table) {
  std::set<int> values;
  std::set<std::string_view> names;
  for (const auto& entry : table) {
    values.insert(static_cast<int>(entry.value));
    names.insert(entry.name);
  }
  EXPECT_EQ(values.size(), N);
  EXPECT_EQ(names.size(), N);
  EXPECT_EQ(*values.begin(), 0);
  EXPECT_EQ(*values.rbegin(), int(N) - 1);
}

TEST(Names, RenderModesRoundTrip) {
  expect_covers_enum(kRenderModeNames);
  for (const auto& [name, mode] : kRenderModeNames) {
    EXPECT_EQ(parse_render_mode(name), mode);
    EXPECT_EQ(render_mode_name(mode), name);
  }
  EXPECT_EQ(render_mode_names().size(), kRenderModeNames.size());
  EXPECT_EQ(test::argument_error_of([] { parse_render_mode("xray", "--mode"); }),
            "--mode 'xray': expected one of fixed, mip, iso, das, das-iso, minip, aip, additive");
}

TEST(Names, FiltersRoundTrip) {
  expect_covers_enum(kFilterNames);
  for (const auto& [name, filter] : kFilterNames) {
    EXPECT_EQ(parse_filter(name), filter);
    EXPECT_EQ(filter_name(filter), name);
  }
  EXPECT_EQ(test::argument_error_of([] { parse_filter("bicubic", "--filter"); }),
            "--filter 'bicubic': expected one of trilinear, nearest, cubic");
}

TEST(Names, DistanceFunctionsRoundTrip) {
  expect_covers_enum(kDistanceFunctionNames);
  for (const auto& [name, fn] : kDistanceFunctionNames) {
    EXPECT_EQ(parse_distance_function(name), fn);
    EXPECT_EQ(distance_function_name(fn), name);
  }
  EXPECT_EQ(distance_function_names().size(), kDistanceFunctionNames.size());
}

TEST(Names, SliceOrientationsAndSlabModesRoundTrip) {
  expect_covers_enum(kSliceOrientationNames);
  expect_covers_enum(kSlabModeNames);
  for (const auto& [name, o] : kSliceOrientationNames) {
    EXPECT_EQ(parse_slice_orientation(name), o);
    EXPECT_EQ(slice_orientation_name(o), name);
  }
  for (const auto& [name, m] : kSlabModeNames) {
    EXPECT_EQ(parse_slab_mode(name), m);
    EXPECT_EQ(slab_mode_name(m), name);
  }
  EXPECT_EQ(test::argument_error_of([] { parse_slab_mode("sum", "--slab-mode"); }),
            "--slab-mode 'sum': expected one of mip, minip, mean");
}

TEST(Names, ViewsAreUniqueAndFound) {
  std::set<std::string> names;
  for (const ViewPreset& v : kViewPresets) {
    names.emplace(v.name);
    EXPECT_EQ(find_view(v.name).name, v.name);
  }
  EXPECT_EQ(names.size(), kViewPresets.size());
  EXPECT_EQ(view_names().size(), kViewPresets.size());
  EXPECT_THROW(find_view("sideways"), Error);
}

}  // namespace
}  // namespace dasray
