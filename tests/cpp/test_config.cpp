// SPDX-License-Identifier: BSD-3-Clause
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <stdexcept>
#include <string>

#include "layerscan/config.hpp"
#include "layerscan/extractor.hpp"

using layerscan::ExtractorConfig;

namespace {

/// Sets the scalar field called name (the table's fields, as Python's setattr does).
void py_like_set(ExtractorConfig& c, const std::string& name, double v) {
#define LAYERSCAN_SET_FIELD(type, field, value, lo, hi, unit, doc) \
  if (name == #field) c.field = static_cast<type>(v);
  LAYERSCAN_CONFIG_FIELDS(LAYERSCAN_SET_FIELD)
#undef LAYERSCAN_SET_FIELD
}

/// Expects validate() to reject the config with a message starting with field.
void expect_rejected(const std::function<void(ExtractorConfig&)>& change,
                     const std::string& field) {
  ExtractorConfig c;
  change(c);
  try {
    layerscan::validate(c);
    FAIL() << "accepted an invalid " << field;
  } catch (const std::invalid_argument& e) {
    EXPECT_EQ(std::string(e.what()).rfind(field + ":", 0), 0u) << e.what();
  }
}

}  // namespace

TEST(Config, DefaultsAreValid) {
  const ExtractorConfig c;
  EXPECT_NO_THROW(layerscan::validate(c));
  EXPECT_EQ(c.num_layers(), 5);
  EXPECT_EQ(c.num_readings(), 221);  // (0.55 - -0.55) / 0.005 + 1
}

TEST(Config, RejectsBadLayerHeights) {
  expect_rejected([](auto& c) { c.layer_heights = {0.5}; }, "layer_heights");
  expect_rejected([](auto& c) { c.layer_heights = {}; }, "layer_heights");
  expect_rejected([](auto& c) { c.layer_heights = {0.1, 0.5, 0.3}; }, "layer_heights");
  expect_rejected([](auto& c) { c.layer_heights = {0.1, 0.1}; }, "layer_heights");
  expect_rejected([](auto& c) { c.layer_heights = {0.1, NAN}; }, "layer_heights");
  expect_rejected([](auto& c) { c.layer_heights = {0.1, INFINITY}; }, "layer_heights");
}

TEST(Config, RejectsBadAnglesAndRanges) {
  expect_rejected([](auto& c) { c.angle_max = c.angle_min; }, "angle_max");
  expect_rejected([](auto& c) { c.angle_increment = 0; }, "angle_increment");
  expect_rejected([](auto& c) { c.angle_increment = -0.01; }, "angle_increment");
  expect_rejected([](auto& c) { c.angle_min = NAN; }, "angle_min");
  expect_rejected([](auto& c) { c.range_max = c.range_min; }, "range_max");
  expect_rejected([](auto& c) { c.range_max = INFINITY; }, "range_max");
  expect_rejected([](auto& c) { c.range_min = -1; }, "range_min");
  expect_rejected([](auto& c) { c.num_threads = -1; }, "num_threads");
  expect_rejected([](auto& c) { c.k_max = c.k_min - 1; }, "k_max");
}

TEST(Config, ExtractorValidatesItsConfig) {
  ExtractorConfig c;
  c.layer_heights = {1.0, 0.5};
  EXPECT_THROW(layerscan::Extractor{c}, std::invalid_argument);
}

TEST(Config, FieldTableMatchesTheStruct) {
  const ExtractorConfig c;
  const auto& fields = layerscan::config_fields();
  ASSERT_FALSE(fields.empty());
  EXPECT_EQ(fields.front().name, "angle_min");
  EXPECT_DOUBLE_EQ(fields.front().default_value, c.angle_min);
  for (const auto& f : fields) {
    EXPECT_FALSE(f.unit.empty()) << f.name;
    EXPECT_FALSE(f.doc.empty()) << f.name;
  }
}

// Each field's table bounds hold its default and are what validate() enforces: a value just
// outside a finite bound is refused, naming the field.
TEST(Config, FieldBoundsAreEnforcedByValidate) {
  for (const auto& f : layerscan::config_fields()) {
    EXPECT_LE(f.lo, f.default_value) << f.name;
    EXPECT_GE(f.hi, f.default_value) << f.name;
    const double step = f.type == "int" ? 1.0 : 1e-6;
    for (const double outside : {f.lo - step, f.hi + step}) {
      if (!std::isfinite(outside)) continue;
      ExtractorConfig c;
      py_like_set(c, f.name, outside);
      try {
        layerscan::validate(c);
        ADD_FAILURE() << f.name << " = " << outside << " was accepted";
      } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find(f.name), std::string::npos) << e.what();
      }
    }
  }
}

TEST(Config, RobustMeanTakesTheWindowBeyondRangeMaxUnlessItReachesIt) {
  layerscan::ExtractorConfig c;  // range_max 5 m
  // A wall at 4.96 m: three points inside (4.93, 4.95, 4.99) and one beyond (5.01): the mean of
  // all four, not of the inside ones (4.957), which read it nearer.
  EXPECT_FLOAT_EQ(c.robust_mean(4.93 + 4.95 + 4.99, 3, 5.01, 1), 4.97f);
  // Points inside only: their mean.
  EXPECT_FLOAT_EQ(c.robust_mean(2.0 + 2.1, 2, 0.0, 0), 2.05f);
  // A mean at or beyond range_max (a surface leaving the range in the reading's bin): the
  // inside points' mean, below range_max as a reading must be.
  EXPECT_FLOAT_EQ(c.robust_mean(4.98 + 4.99, 2, 5.04 + 5.06, 2), 4.985f);
  EXPECT_LT(c.robust_mean(4.999, 1, 5.2, 1), static_cast<float>(c.range_max));
}
