// --view presets: the handedness of the standard radiological views, proved on a synthetic
// asymmetric volume. LPS world: +x is the patient's LEFT, +y POSTERIOR, +z SUPERIOR, so a blob
// at low x, low y and high z sits on the patient's right, anterior and superior.
#include <gtest/gtest.h>

#include <cmath>
#include <string>

#include "dasray/view_presets.h"
#include "dasray/image.h"
#include "dasray/io.h"
#include "dasray/render.h"
#include "dasray/transfer_function.h"
#include "test_support.h"

namespace dasray {
namespace {

namespace fs = std::filesystem;

constexpr Dims kDims{24, 28, 32};  // distinct sizes, so a swapped axis shows
const Vec3 kSpacing{1.0, 1.2, 0.9};

// A bright ball (radius 3 voxels) centred at world `blob_mm`, in a volume stored with the given
// direction cosines and origin (world = origin + direction * (index * spacing)).
Volume asymmetric_volume(Vec3 blob_mm, const Mat3& direction, Vec3 origin) {
  Volume v(kDims, ScalarType::uint8, kSpacing, origin);
  v.set_direction(direction);
  for (std::int64_t k = 0; k < kDims.z; ++k)
    for (std::int64_t j = 0; j < kDims.y; ++j)
      for (std::int64_t i = 0; i < kDims.x; ++i) {
        const Vec3 p = origin + direction * mul(Vec3{double(i), double(j), double(k)}, kSpacing);
        if (length(p - blob_mm) <= 3.0) v.set_value(i, j, k, 200);
      }
  v.update_range();
  return v;
}

// The blob's world position: 3 voxels in from the patient's right, anterior and superior faces.
Vec3 blob_world() { return {3 * kSpacing.x, 3 * kSpacing.y, (kDims.z - 4) * kSpacing.z}; }

Volume lps_volume() { return asymmetric_volume(blob_world(), Mat3::identity(), {0, 0, 0}); }

// The same anatomy stored the other way round along i (as a RAS-ordered file would be): voxel i
// lies at world x = (nx - 1 - i) * sx. Rendering in patient space must not mirror it.
Volume flipped_volume() {
  const Mat3 flip_x = Mat3::from_columns({-1, 0, 0}, {0, 1, 0}, {0, 0, 1});
  return asymmetric_volume(blob_world(), flip_x, {(kDims.x - 1) * kSpacing.x, 0, 0});
}

struct Centroid {
  double x = 0, y = 0;  // fractions of the width / height; y = 0 is the top row
};

Centroid bright_centroid(const ImageF& image) {
  double sum = 0, sx = 0, sy = 0;
  for (int y = 0; y < image.height; ++y)
    for (int x = 0; x < image.width; ++x) {
      const double w = image.at(x, y, 0);
      sum += w;
      sx += w * (x + 0.5);
      sy += w * (y + 0.5);
    }
  EXPECT_GT(sum, 0) << "the blob is not in the image";
  return {sx / sum / image.width, sy / sum / image.height};
}

Centroid render_view(const Volume& volume, const std::string& view, double azimuth = 0, double elevation = 0) {
  RenderParams p;
  p.width = p.height = 64;
  p.camera.orthographic = true;
  p.camera.azimuth_deg = azimuth;
  p.camera.elevation_deg = elevation;
  p.jitter = false;
  p.shading.enabled = false;
  apply_view(view, p.camera);
  return bright_centroid(render(volume, make_window(100, 50, 0.5f), p).image);
}

enum Side { kLeft, kRight, kTop, kBottom };

void expect_side(const Centroid& c, Side horizontal, Side vertical, const std::string& what) {
  if (horizontal == kLeft) {
    EXPECT_LT(c.x, 0.45) << what << ": expected the blob in the left half";
  }
  if (horizontal == kRight) {
    EXPECT_GT(c.x, 0.55) << what << ": expected the blob in the right half";
  }
  if (vertical == kTop) {
    EXPECT_LT(c.y, 0.45) << what << ": expected the blob in the top half";
  }
  if (vertical == kBottom) {
    EXPECT_GT(c.y, 0.55) << what << ": expected the blob in the bottom half";
  }
}

// Where the right-anterior-superior blob must show in each view (view_presets.h's table).
struct Expected {
  const char* view;
  Side horizontal, vertical;
};
constexpr Expected kExpected[] = {
    {"anterior", kLeft, kTop},    // patient's right on the image left (radiological), head up
    {"posterior", kRight, kTop},  // from behind: the patient's right is on the image right
    {"left", kLeft, kTop},        // from the patient's left: the face (anterior) on the image left
    {"right", kRight, kTop},      // from the patient's right: the face on the image right
    {"superior", kRight, kTop},   // from above the head: face up, patient's right on the image right
    {"inferior", kLeft, kTop},    // from the feet: face up, patient's right on the image left
};

TEST(ViewPresets, RightAnteriorSuperiorBlobLandsWhereTheConventionSays) {
  const Volume volume = lps_volume();
  for (const Expected& e : kExpected) expect_side(render_view(volume, e.view), e.horizontal, e.vertical, e.view);
}

TEST(ViewPresets, DirectionCosinesAreHonouredSoAFlippedFileIsNotMirrored) {
  const Volume volume = flipped_volume();
  ASSERT_EQ(volume.value_at(kDims.x - 1 - 3, 3, kDims.z - 4), 200);  // stored at high i
  for (const Expected& e : kExpected) expect_side(render_view(volume, e.view), e.horizontal, e.vertical, e.view);
}

TEST(ViewPresets, AzimuthAndElevationAreOffsetsOnTopOfTheView) {
  CameraParams c;
  c.azimuth_deg = 20;
  c.elevation_deg = -30;
  apply_view("left", c);
  EXPECT_DOUBLE_EQ(c.azimuth_deg, 110);
  EXPECT_DOUBLE_EQ(c.elevation_deg, -30);
  CameraParams top;
  apply_view("superior", top);
  EXPECT_DOUBLE_EQ(top.azimuth_deg, 180);
  EXPECT_DOUBLE_EQ(top.elevation_deg, 90);
  // Anterior + 180 degrees of azimuth is the posterior view.
  const Volume volume = lps_volume();
  expect_side(render_view(volume, "anterior", 180), kRight, kTop, "anterior --azimuth 180");
  // Superior tilted 90 degrees back down (elevation -90) is the posterior view from behind.
  expect_side(render_view(volume, "superior", 0, -90), kRight, kTop, "superior --elevation -90");
}

TEST(ViewPresets, BadNamesAndElevationsPastThePoleAreArgumentErrors) {
  CameraParams c;
  try {
    apply_view("sideways", c);
    FAIL() << "no error";
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::argument);
    EXPECT_NE(std::string(e.what()).find("anterior, posterior, left, right, superior, inferior"), std::string::npos)
        << e.what();
  }
  c.elevation_deg = 10;
  EXPECT_THROW(apply_view("superior", c), Error);
  c.elevation_deg = -10;
  EXPECT_THROW(apply_view("inferior", c), Error);
}

// The same through the command line: a raw file with its sidecar, --view on dasray render.
TEST(ViewPresets, CliRendersTheViewsAndRejectsBadOnes) {
  const fs::path dir = test::temp_dir();
  write_raw(dir / "blob.raw", lps_volume());
  for (const Expected& e : kExpected) {
    const fs::path png = dir / (std::string(e.view) + ".png");
    std::string text;
    ASSERT_EQ(0, test::run_cli("render '" + (dir / "blob.raw").string() + "' --view " + e.view +
                                   " --ortho --no-shading --no-jitter --window 50 --level 100 --size 64x64 --fit box -o '" +
                                   png.string() + "'",
                               &text))
        << text;
    const Image8 image = read_png(png);
    ImageF f{image.width, image.height, 4, std::vector<float>(std::size_t(image.width) * image.height * 4)};
    for (int y = 0; y < image.height; ++y)
      for (int x = 0; x < image.width; ++x) f.at(x, y, 0) = image.at(x, y, 0);
    expect_side(bright_centroid(f), e.horizontal, e.vertical, std::string("CLI --view ") + e.view);
  }
  std::string text;
  EXPECT_EQ(2, test::run_cli("render --phantom sphere --phantom-size 16 --view sideways -o '" +
                                 (dir / "x.png").string() + "'",
                             &text));
  EXPECT_NE(text.find("sideways"), std::string::npos) << text;
  EXPECT_EQ(2, test::run_cli("render --phantom sphere --phantom-size 16 --view superior --elevation 5 -o '" +
                                 (dir / "x.png").string() + "'",
                             &text));
  EXPECT_NE(text.find("elevation"), std::string::npos) << text;
  EXPECT_FALSE(fs::exists(dir / "x.png"));
  EXPECT_EQ(0, test::run_cli("render --help", &text));
  EXPECT_NE(text.find("--view"), std::string::npos);
  EXPECT_NE(text.find("radiological axial"), std::string::npos) << text;
}

}  // namespace
}  // namespace dasray
