// The viewer's messages: malformed input refused with a reason, absurd sizes clamped, unknown
// presets and modes refused, and a view turned into the render parameters it names.
#include <gtest/gtest.h>

#include "dasray/error.h"
#include "dasray/names.h"
#include "dasray/phantom.h"
#include "protocol.h"

using namespace dasray;
using namespace dasray::serve;

namespace {

std::string refusal(const std::string& text) {
  try {
    parse_client_message(text);
  } catch (const Error& e) {
    EXPECT_EQ(e.kind(), ErrorKind::argument);
    return e.what();
  }
  return "";
}

}  // namespace

TEST(Protocol, ParsesAFullViewMessage) {
  const ClientMessage m = parse_client_message(R"({"type":"view","seq":42,"moving":true,"width":640,"height":480,
    "camera":{"azimuth":30,"elevation":-20,"zoom":1.5,"pan":[0.1,-0.2],"ortho":true},
    "mode":"mip","preset":"ct-soft","window":400,"level":40,"iso":300,"d1":0.5,"d2":3,
    "distance":"f2","crop":[0,10,0,20,0,30],"clip":[0,0,1,-5],"unknown":"ignored"})");
  ASSERT_EQ(m.type, "view");
  const ViewRequest& v = m.view;
  EXPECT_EQ(v.seq, 42);
  EXPECT_TRUE(v.moving);
  EXPECT_EQ(v.width, 640);
  EXPECT_EQ(v.height, 480);
  EXPECT_EQ(v.camera.azimuth_deg, 30);
  EXPECT_EQ(v.camera.elevation_deg, -20);
  EXPECT_EQ(v.camera.pan_y, -0.2);
  EXPECT_TRUE(v.camera.orthographic);
  EXPECT_EQ(v.preset, "ct-soft");
  EXPECT_EQ(*v.window, 400);
  ASSERT_TRUE(v.crop && v.clip);
  EXPECT_EQ(v.crop->z1, 30);
  EXPECT_EQ(v.clip->d, -5);
  const RenderParams p = render_params_for(v);
  EXPECT_EQ(p.mode, RenderMode::mip);
  EXPECT_EQ(p.das.d2, 3.0f);
  EXPECT_EQ(p.isovalue, 300);
  EXPECT_EQ(p.distance.fn, DistanceFunction::f2);
}

TEST(Protocol, DefaultsFillWhatIsMissing) {
  const ViewRequest v = parse_client_message(R"({"type":"view"})").view;
  EXPECT_EQ(v.width, 512);
  EXPECT_EQ(v.mode, "das");
  EXPECT_FALSE(v.window || v.crop || v.clip || v.isovalue);
}

TEST(Protocol, ClampsAbsurdSizes) {
  EXPECT_EQ(parse_client_message(R"({"type":"view","width":100000000,"height":-5})").view.width, kMaxSide);
  EXPECT_EQ(parse_client_message(R"({"type":"view","width":100000000,"height":-5})").view.height, kMinSide);
  EXPECT_EQ(parse_client_message(R"({"type":"view","width":1e300})").view.width, kMaxSide);
}

TEST(Protocol, ScalesAnOversizedCanvasDownWholeKeepingItsAspect) {
  // A 1-up view at devicePixelRatio 2: clamping the width alone (2048x1600) would stretch the
  // picture over the page's 16:10 canvas.
  const ViewRequest v = parse_client_message(R"({"type":"view","width":2560,"height":1600})").view;
  EXPECT_EQ(v.width, kMaxSide);
  EXPECT_EQ(v.height, kMaxSide * 1600 / 2560);
  const ViewRequest tall = parse_client_message(R"({"type":"view","width":1000,"height":4000})").view;
  EXPECT_EQ(tall.width, 512);
  EXPECT_EQ(tall.height, kMaxSide);
  EXPECT_EQ(parse_client_message(R"({"type":"view","width":1278,"height":798})").view.width, 1278);
}

TEST(Protocol, RefusesMalformedMessagesWithAReason) {
  EXPECT_NE(refusal("{not json").find("malformed JSON"), std::string::npos);
  EXPECT_NE(refusal("[1,2]").find("object"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"explode"})").find("unknown message type"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","preset":"ct-unicorn"})").find("unknown preset 'ct-unicorn'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","mode":"xray"})").find("unknown mode"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","width":"big"})").find("'width'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","camera":{"elevation":120}})").find("'elevation'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","camera":{"zoom":0}})").find("'zoom'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","crop":[1,2,3]})").find("'crop'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","crop":[5,1,0,1,0,1]})").find("x0 <= x1"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","clip":[0,0,0,1]})").find("normal"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","tf":[[0,1,1,1,2]]})").find("'tf'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","d1":2,"d2":1})").find("'d2'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","seq":-1})").find("'seq'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"open"})").find("path"), std::string::npos);
  EXPECT_NE(refusal(std::string(kMaxMessageBytes + 1, ' ')).find("too long"), std::string::npos);
}

TEST(Protocol, WindowLevelRemapsThePresetRange) {
  const Volume v = make_constant({4, 4, 4}, 0);
  ViewRequest view;
  view.preset = "ct-bone";  // 150..1500 HU
  const TransferFunction plain = transfer_function_for(view, v, "gray");
  EXPECT_EQ(plain.value_lo(), 150);
  view.window = 200;
  view.level = 100;
  const TransferFunction moved = transfer_function_for(view, v, "gray");
  EXPECT_DOUBLE_EQ(moved.value_lo(), 0);
  EXPECT_DOUBLE_EQ(moved.value_hi(), 200);
  view.preset = "window";
  EXPECT_DOUBLE_EQ(transfer_function_for(view, v, "gray").value_hi(), 200);
  view.tf = {{-10, {1, 0, 0, 0}}, {10, {1, 1, 1, 0.5f}}};
  EXPECT_EQ(transfer_function_for(view, v, "gray").name(), "custom");
}

TEST(Protocol, FramesCarryTheirHeaderLengthAndSequence) {
  FrameInfo info;
  info.seq = 7;
  info.format = "png";
  const std::string frame = pack_frame(frame_header(info), {1, 2, 3});
  const std::uint32_t n = std::uint8_t(frame[0]) | std::uint8_t(frame[1]) << 8 | std::uint8_t(frame[2]) << 16 |
                          std::uint32_t(std::uint8_t(frame[3])) << 24;
  const auto header = nlohmann::json::parse(frame.substr(4, n));
  EXPECT_EQ(header["seq"], 7);
  EXPECT_EQ(frame.size(), 4 + n + 3);
  EXPECT_EQ(frame.back(), 3);
}

// Driven from the library's tables, not a list here: every mode and distance function the
// library names is accepted and becomes that enum; a name outside the table is refused.
TEST(Protocol, AcceptsEveryNameTheLibraryKnowsAndNoOther) {
  for (const auto& [name, mode] : kRenderModeNames) {
    const ViewRequest v =
        parse_client_message(R"({"type":"view","mode":")" + std::string(name) + R"("})").view;
    EXPECT_EQ(render_params_for(v).mode, mode) << name;
    EXPECT_EQ(refusal(R"({"type":"view","mode":")" + std::string(name) + R"(-x"})").find("unknown mode"), 0u);
  }
  for (const auto& [name, fn] : kDistanceFunctionNames) {
    const ViewRequest v =
        parse_client_message(R"({"type":"view","distance":")" + std::string(name) + R"("})").view;
    EXPECT_EQ(render_params_for(v).distance.fn, fn) << name;
  }
  EXPECT_EQ(refusal(R"({"type":"view","distance":"f5"})").find("unknown distance function 'f5'"), 0u);
}

TEST(Protocol, DefaultsAreTheLibrarysRenderDefaults) {
  const RenderParams p = render_params_for(parse_client_message(R"({"type":"view"})").view);
  const RenderParams library;
  EXPECT_EQ(p.das.d1, library.das.d1);
  EXPECT_EQ(p.das.d2, library.das.d2);
  EXPECT_EQ(p.step_voxels, library.step_voxels);
}

// Issue 19's 3D additions: the orbit centre, the gradient-opacity curve, the clinical presets
// and the pick message.
TEST(Protocol, OrbitCentreFitsTheCameraAboutThePoint) {
  const Volume v = make_constant({40, 30, 20}, 0);
  const ViewRequest view =
      parse_client_message(R"({"type":"view","camera":{"azimuth":0,"centre":[5,-3,7]}})").view;
  ASSERT_TRUE(view.orbit_centre);
  const RenderParams p = render_params_for(view, v);
  EXPECT_EQ(p.camera.fit_center_mm.x, 5);
  EXPECT_EQ(p.camera.fit_center_mm.z, 7);
  EXPECT_DOUBLE_EQ(p.camera.fit_radius_mm, world_radius(v));  // the zoom keeps its meaning
  const Camera cam = Camera::fit(p.camera, v, 64, 64);
  // The centre pixel's ray passes through the centre point (anterior view: along +y).
  const Ray r = cam.ray(32, 32);
  const double t = (-3 - r.origin.y) / r.direction.y;
  EXPECT_NEAR(r.origin.x + t * r.direction.x, 5, 0.05 * world_radius(v));
  EXPECT_NEAR(r.origin.z + t * r.direction.z, 7, 0.05 * world_radius(v));
  EXPECT_FALSE(parse_client_message(R"({"type":"view"})").view.orbit_centre);
}

TEST(Protocol, GradientOpacityOverridesThePresets) {
  const Volume v = make_constant({8, 8, 8}, 0);
  ViewRequest view = parse_client_message(R"({"type":"view","preset":"ct-bone","gradient_opacity":[[50,1],[0,0.2]]})").view;
  TransferFunction tf = transfer_function_for(view, v, "ct-bone");
  ASSERT_EQ(tf.gradient_opacity().size(), 2u);
  EXPECT_EQ(tf.gradient_opacity()[0].magnitude, 0);  // sorted
  EXPECT_FLOAT_EQ(tf.gradient_factor(25), 0.6f);
  // A clinical preset brings its own curve (Slicer's CT-AAA: "4 0 1 255 1", a constant 1), also
  // when remapped to a window, and its shading.
  view = parse_client_message(R"({"type":"view","preset":"CT-AAA","window":500,"level":100})").view;
  tf = transfer_function_for(view, v, "ct-bone");
  ASSERT_EQ(tf.gradient_opacity().size(), 2u);
  EXPECT_EQ(tf.gradient_opacity()[1].magnitude, 255);
  EXPECT_DOUBLE_EQ(tf.value_lo(), 100 - 250);
  EXPECT_TRUE(render_params_for(view).shading.enabled);
  view = parse_client_message(R"({"type":"view","preset":"CT-Fat"})").view;
  EXPECT_FALSE(render_params_for(view).shading.enabled);  // Slicer's CT-Fat is flat
  // [] removes it.
  view = parse_client_message(R"({"type":"view","preset":"CT-AAA","gradient_opacity":[]})").view;
  EXPECT_TRUE(transfer_function_for(view, v, "ct-bone").gradient_opacity().empty());
  EXPECT_NE(refusal(R"({"type":"view","gradient_opacity":[[1,2]]})").find("'gradient_opacity'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","gradient_opacity":[[-1,0.5]]})").find("'gradient_opacity'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","gradient_opacity":[5]})").find("'gradient_opacity'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","gradient_opacity":"steep"})").find("'gradient_opacity'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","camera":{"centre":[1,2]}})").find("'centre'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","camera":{"centre":[1,2,1e9]}})").find("'centre'"), std::string::npos);
}

TEST(Protocol, PickNamesAPixelOfItsView) {
  const ClientMessage m = parse_client_message(R"({"type":"pick","seq":3,"width":200,"height":100,"x":199,"y":7})");
  EXPECT_EQ(m.type, "pick");
  EXPECT_EQ(m.view.seq, 3);
  EXPECT_EQ(m.pick.x, 199);
  EXPECT_EQ(m.pick.y, 7);
  EXPECT_NE(refusal(R"({"type":"pick","width":200,"height":100,"x":200,"y":7})").find("'x'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"pick","width":200,"height":100,"x":2,"y":-1})").find("'y'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"pick","width":200,"height":100})").find("'x'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"pick","width":200,"height":100,"x":"left","y":1})").find("'x'"), std::string::npos);
  EXPECT_TRUE(parse_client_message(R"({"type":"open","path":"a.nrrd","labels":true})").open.labels);
  EXPECT_NE(refusal(R"({"type":"open","path":"a.nrrd","labels":"yes"})").find("'labels'"), std::string::npos);
}

// Issue 13's sampling options in the viewer: pre-integration, the DAS rule with its tolerance,
// and the reconstruction filter reach the render parameters; bad values are refused naming the
// field; combinations the library refuses come back as render()'s own message.
TEST(Protocol, SamplingOptionsReachTheRenderParameters) {
  const ViewRequest v = parse_client_message(
      R"({"type":"view","mode":"das","preintegrate":true,"das_rule":"bounded","das_tolerance":0.004,"d2":3,"filter":"nearest"})")
                            .view;
  const RenderParams p = render_params_for(v);
  EXPECT_TRUE(p.preintegrate);
  EXPECT_EQ(p.das.rule, DasRule::bounded);
  EXPECT_FLOAT_EQ(p.das.tolerance, 0.004f);
  EXPECT_FLOAT_EQ(p.das.d2, 3.0f);
  EXPECT_EQ(p.filter, Filter::nearest);
  for (const auto& [name, filter] : kFilterNames)
    EXPECT_EQ(render_params_for(parse_client_message(R"({"type":"view","filter":")" + std::string(name) + R"("})").view).filter,
              filter)
        << name;
  // Left out: the library's defaults (paper rule, its tolerance, trilinear, no pre-integration).
  const RenderParams d = render_params_for(parse_client_message(R"({"type":"view","filter":null})").view);
  const RenderParams library;
  EXPECT_FALSE(d.preintegrate);
  EXPECT_EQ(d.das.rule, DasRule::paper);
  EXPECT_EQ(d.das.tolerance, library.das.tolerance);
  EXPECT_EQ(d.filter, Filter::trilinear);
  // A clinical preset brings its interpolation; the view's filter overrides it.
  ViewRequest clinical = parse_client_message(R"({"type":"view","preset":"CT-Bone","filter":"cubic"})").view;
  EXPECT_EQ(render_params_for(clinical).filter, Filter::cubic);
  clinical.filter.clear();
  EXPECT_EQ(render_params_for(clinical).filter, Filter::trilinear);  // CT-Bone's interpolation="1"
}

TEST(Protocol, RefusesBadSamplingOptionsNamingTheField) {
  EXPECT_NE(refusal(R"({"type":"view","preintegrate":"yes"})").find("'preintegrate'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","preintegrate":1})").find("'preintegrate'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","das_rule":"fast"})").find("'das_rule'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","das_rule":3})").find("'das_rule'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","das_tolerance":0})").find("'das_tolerance'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","das_tolerance":1.5})").find("'das_tolerance'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","das_tolerance":"small"})").find("'das_tolerance'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","filter":"lanczos"})").find("'filter'"), std::string::npos);
  EXPECT_NE(refusal(R"({"type":"view","filter":true})").find("'filter'"), std::string::npos);
  // The edges of the ranges are accepted.
  EXPECT_FLOAT_EQ(parse_client_message(R"({"type":"view","das_tolerance":1e-6})").view.das_tolerance, 1e-6f);
  EXPECT_FLOAT_EQ(parse_client_message(R"({"type":"view","das_tolerance":1})").view.das_tolerance, 1.0f);
}

TEST(Protocol, TheLibrarysRefusalsOfACombinationReachTheView) {
  const Volume v = make_shepp_logan(16);
  const auto render_message = [&](const std::string& text) -> std::string {
    const ViewRequest view = parse_client_message(text).view;
    RenderParams p = render_params_for(view, v);
    p.width = p.height = 16;
    try {
      render(v, transfer_function_for(view, v, "gray"), p);
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  };
  EXPECT_EQ(render_message(R"({"type":"view","mode":"das","das_rule":"bounded","filter":"cubic"})"),
            "--filter cubic: not with --das-rule bounded (its bounds are the trilinear field's)");
  EXPECT_EQ(render_message(R"({"type":"view","mode":"das","preintegrate":true,"gradient_opacity":[[0,0],[10,1]]})"),
            "--preintegrate: not with gradient-magnitude opacity");
  // The same options one at a time render.
  EXPECT_EQ(render_message(R"({"type":"view","mode":"das","das_rule":"bounded","preintegrate":true})"), "");
  EXPECT_EQ(render_message(R"({"type":"view","mode":"fixed","filter":"cubic","preintegrate":true})"), "");
}
