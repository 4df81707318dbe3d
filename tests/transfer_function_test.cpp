// Transfer functions: interpolation, validation, JSON files and the extinction table.
#include <gtest/gtest.h>

#include <cmath>
#include <fstream>

#include "dasray/error.h"
#include "dasray/phantom.h"
#include "dasray/transfer_function.h"
#include "test_support.h"

using namespace dasray;

TEST(TransferFunction, InterpolatesLinearlyAndClampsAtTheEnds) {
  const TransferFunction tf({{0, {0, 0, 0, 0}}, {10, {1, 0.5f, 0, 0.8f}}});
  EXPECT_FLOAT_EQ(tf.evaluate(5).r, 0.5f);
  EXPECT_FLOAT_EQ(tf.evaluate(5).a, 0.4f);
  EXPECT_FLOAT_EQ(tf.evaluate(-3).a, 0.0f);
  EXPECT_FLOAT_EQ(tf.evaluate(99).g, 0.5f);
}

TEST(TransferFunction, RejectsUnsortedOrOutOfRangePoints) {
  EXPECT_THROW(TransferFunction({{5, {0, 0, 0, 0}}, {1, {0, 0, 0, 0}}}), Error);
  EXPECT_THROW(TransferFunction(std::vector<TfPoint>{{0, {0, 0, 0, 1.5f}}}), Error);
  EXPECT_THROW(TransferFunction(std::vector<TfPoint>{{NAN, {0, 0, 0, 0}}}), Error);
  EXPECT_THROW(TransferFunction(std::vector<TfPoint>{}), Error);
}

TEST(TransferFunction, TableStoresExtinction) {
  const TransferFunction tf({{0, {1, 1, 1, 0.5f}}, {1, {1, 1, 1, 0.5f}}});
  const TfTable table = TfTable::build(tf, 0, 1, 16);
  EXPECT_NEAR(table.lookup(0.5f).a, -std::log(0.5), 1e-6);
}

TEST(TransferFunction, PresetsCoverTheirTissues) {
  const Volume v = make_constant({2, 2, 2}, 0);
  EXPECT_GT(make_preset("ct-bone", v).evaluate(1000).a, 0.3f);
  EXPECT_EQ(make_preset("ct-bone", v).evaluate(20).a, 0.0f);  // brain is transparent
  EXPECT_GT(make_preset("ct-lung", v).evaluate(-850).a, 0.0f);
  EXPECT_GT(make_preset("ct-angio", v).evaluate(300).a, 0.2f);
  try {
    make_preset("nope", v);
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("ct-bone"), std::string::npos);
  }
}

TEST(TransferFunction, LoadsJsonAndNamesBadPoints) {
  const auto dir = test::temp_dir();
  {
    std::ofstream(dir / "good.json") << R"({"name":"t","points":[{"value":0,"color":[0,0,0],"opacity":0},
                                                             {"value":100,"color":[1,1,1],"opacity":0.5}]})";
    std::ofstream(dir / "bad.json") << R"({"points":[{"value":0,"color":[0,0],"opacity":0}]})";
    std::ofstream(dir / "broken.json") << "{ not json";
  }
  const TransferFunction tf = load_transfer_function(dir / "good.json");
  EXPECT_EQ(tf.name(), "t");
  EXPECT_FLOAT_EQ(tf.evaluate(50).a, 0.25f);
  try {
    load_transfer_function(dir / "bad.json");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("point 0"), std::string::npos) << e.what();
  }
  EXPECT_THROW(load_transfer_function(dir / "broken.json"), Error);
  EXPECT_THROW(load_transfer_function(dir / "missing.json"), Error);
}

TEST(TransferFunction, WindowLevelRamp) {
  const TransferFunction tf = make_window(40, 400);
  EXPECT_FLOAT_EQ(tf.evaluate(40).r, 0.5f);
  EXPECT_FLOAT_EQ(tf.evaluate(-160).r, 0.0f);
  EXPECT_THROW(make_window(0, 0), Error);
}
