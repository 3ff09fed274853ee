#include "robot/tools/fk_rows.h"

#include <gtest/gtest.h>

#include <sstream>

namespace ctcr::robot::tools {
namespace {

TEST(FkRows, ParsesSixNumbersSeparatedBySpacesTabsOrCommas) {
  const auto a = ParseJointRow("0.5 -1\t2, -57 -40 -20");
  ASSERT_TRUE(a && a->ok);
  EXPECT_EQ(a->values[0], 0.5);
  EXPECT_EQ(a->values[5], -20.0);
  EXPECT_FALSE(ParseJointRow(""));
  EXPECT_FALSE(ParseJointRow("   "));
  EXPECT_FALSE(ParseJointRow("  # comment 1 2 3"));
}

TEST(FkRows, RejectsMalformedRowsWithAReason) {
  for (const char* bad : {"1 2 3 4 5", "1 2 3 4 5 6 7", "1 2 x 4 5 6", "1 2 3 4 5 6abc", "nan 0 0 0 0 0",
                          "inf 0 0 0 0 0"}) {
    const auto r = ParseJointRow(bad);
    ASSERT_TRUE(r) << bad;
    EXPECT_FALSE(r->ok) << bad;
    EXPECT_FALSE(r->error.empty());
  }
  EXPECT_NE(ParseJointRow("1 2 x 4 5 6")->error.find("field 3"), std::string::npos);
  EXPECT_TRUE(ParseTargetRow("1 2 3")->ok);
  EXPECT_FALSE(ParseTargetRow("1 2")->ok);
}

TEST(FkRows, RunGoesOnAfterBadRowsAndNamesTheirLines) {
  const CtcrModel model;
  std::istringstream in(
      "# header\n"
      "0 0 0 -40 -20 0\n"
      "0 0 0 -40 -20\n"
      "0 0 0 -40 -20 5\n"      // beta_outer > 0: violates the limits
      "0 0 0 -40 -20 0\n");
  std::ostringstream out, err;
  const int failed = RunFk(model, in, "rows.txt", out, err);
  EXPECT_EQ(failed, 2);
  EXPECT_NE(err.str().find("rows.txt:3: expected 6 numbers, got 5"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("rows.txt:4: joints violate"), std::string::npos) << err.str();
  // Two good rows, identical, tip in mm of the first reference row (0.05 mm).
  std::istringstream res(out.str());
  double x, y, z, qw, qx, qy, qz;
  for (int k = 0; k < 2; ++k) {
    ASSERT_TRUE(res >> x >> y >> z >> qw >> qx >> qy >> qz);
    EXPECT_NEAR(x, 12.527, 0.05);
    EXPECT_NEAR(y, 0.0, 0.05);
    EXPECT_NEAR(z, 97.204, 0.05);
    EXPECT_NEAR(qw * qw + qx * qx + qy * qy + qz * qz, 1.0, 1e-8);
  }
  EXPECT_FALSE(res >> x);
}

}  // namespace
}  // namespace ctcr::robot::tools
