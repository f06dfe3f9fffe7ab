// JsonNode: typed values out of a JSON document, and one-line `file:key: message` errors whose
// key is the whole path down to the bad value.
#include <gtest/gtest.h>

#include <cmath>

#include "core/json_reader.h"
#include "tests/test_util.h"

namespace ringsim {
namespace {

using testing::ErrorOf;

const nlohmann::json kDoc = nlohmann::json::parse(R"({
  "n": 3, "big": 5000000000, "negative": -2, "x": 1.5, "none": null, "name": "ring",
  "point": [1, 2, 3], "with_null": [1, null, 3], "pixel": [4, 5],
  "detectors": {"ring": {"points": [{"mean": 0.25}, {"mean": null}]}}
})");

TEST(JsonNode, ReadsTypedValues) {
  const JsonNode root(kDoc, "s.json");
  EXPECT_EQ(root["n"].Int(), 3);
  EXPECT_EQ(root["big"].Integer(), 5000000000);
  EXPECT_EQ(root["big"].Unsigned(), 5000000000u);
  EXPECT_EQ(root["x"].Number(), 1.5);
  EXPECT_EQ(root["x"].NumberOrNull(), 1.5);
  EXPECT_EQ(root["name"].String(), "ring");
  EXPECT_EQ(root["point"].Vector3(), Eigen::Vector3d(1, 2, 3));
  EXPECT_EQ(root["pixel"].Vector2(), Eigen::Vector2d(4, 5));
  EXPECT_EQ(root["detectors"]["ring"]["points"].ArraySize(), 2u);
  EXPECT_EQ(root["detectors"]["ring"]["points"][0]["mean"].Number(), 0.25);
  EXPECT_EQ(root["detectors"].Keys(), std::vector<std::string>{"ring"});
  EXPECT_TRUE(root.Has("none"));
  EXPECT_FALSE(root.Has("absent"));
  EXPECT_FALSE(root["n"].Has("n"));  // not an object: nothing to have, and no error
}

// summary.json writes NaN (a statistic of no samples) as null; only NumberOrNull reads it back.
TEST(JsonNode, NullIsNaNOnlyWhereAsked) {
  const JsonNode root(kDoc, "s.json");
  EXPECT_TRUE(std::isnan(root["none"].NumberOrNull()));
  EXPECT_TRUE(std::isnan(root["detectors"]["ring"]["points"][1]["mean"].NumberOrNull()));
  const Eigen::Vector3d with_null = root["with_null"].Vector3OrNulls();
  EXPECT_EQ(with_null.x(), 1);
  EXPECT_TRUE(std::isnan(with_null.y()));
  EXPECT_EQ(with_null.z(), 3);
  EXPECT_EQ(ErrorOf([&] { root["none"].Number(); }), "s.json:none: expected a number");
  EXPECT_EQ(ErrorOf([&] { root["with_null"].Vector3(); }), "s.json:with_null: expected [x, y, z]");
}

TEST(JsonNode, MissingKeyNamesTheWholePath) {
  const JsonNode root(kDoc, "s.json");
  EXPECT_EQ(ErrorOf([&] { root["absent"]; }), "s.json:absent: missing");
  EXPECT_EQ(ErrorOf([&] { root["detectors"]["ring"]["points"][1]["median"]; }),
            "s.json:detectors.ring.points[1].median: missing");
  EXPECT_EQ(ErrorOf([&] { root["detectors"]["ring"]["points"][1]["mean"].Fail("too large"); }),
            "s.json:detectors.ring.points[1].mean: too large");
}

TEST(JsonNode, WrongTypeSaysWhatWasExpected) {
  const JsonNode root(kDoc, "s.json");
  EXPECT_EQ(ErrorOf([&] { root["name"].Number(); }), "s.json:name: expected a number");
  EXPECT_EQ(ErrorOf([&] { root["name"].NumberOrNull(); }), "s.json:name: expected a number or null");
  EXPECT_EQ(ErrorOf([&] { root["x"].Integer(); }), "s.json:x: expected an integer");
  EXPECT_EQ(ErrorOf([&] { root["big"].Int(); }), "s.json:big: out of range");
  EXPECT_EQ(ErrorOf([&] { root["negative"].Unsigned(); }), "s.json:negative: expected a non-negative integer");
  EXPECT_EQ(ErrorOf([&] { root["n"].String(); }), "s.json:n: expected a string");
  EXPECT_EQ(ErrorOf([&] { root["n"].ArraySize(); }), "s.json:n: expected an array");
  EXPECT_EQ(ErrorOf([&] { root["n"].Keys(); }), "s.json:n: expected an object");
  EXPECT_EQ(ErrorOf([&] { root["n"]["m"]; }), "s.json:n: expected an object");
  EXPECT_EQ(ErrorOf([&] { root["name"][0]; }), "s.json:name: expected an array");
  EXPECT_EQ(ErrorOf([&] { root["pixel"].Vector3(); }), "s.json:pixel: expected [x, y, z]");
  EXPECT_EQ(ErrorOf([&] { root["point"].Vector2(); }), "s.json:point: expected [x, y]");
  EXPECT_EQ(ErrorOf([&] { root["pixel"].Vector3OrNulls(); }), "s.json:pixel: expected [x, y, z]");
  EXPECT_EQ(ErrorOf([&] { root["name"].Vector3OrNulls(); }), "s.json:name: expected an array");
}

TEST(JsonNode, IndexOutOfRangeIsMissing) {
  const JsonNode root(kDoc, "s.json");
  EXPECT_EQ(ErrorOf([&] { root["detectors"]["ring"]["points"][2]; }),
            "s.json:detectors.ring.points[2]: missing (the array has 2 entries)");
}

// A node of a document with no file (a JSON string in memory) names only the key.
TEST(JsonNode, WithoutAFileTheMessageStartsAtTheKey) {
  const JsonNode root(kDoc, "");
  EXPECT_EQ(ErrorOf([&] { root["point"][1].String(); }), "point[1]: expected a string");
}

}  // namespace
}  // namespace ringsim
