#include "robot/tools/fk_rows.h"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

namespace ctcr::robot::tools {
namespace {

TEST(FkRows, ParsesSixNumbersSeparatedBySpacesTabsOrCommas) {
  const auto a = ParseFkRow("0.5 -1\t2, -57 -40 -20");
  ASSERT_TRUE(a && a->ok);
  EXPECT_EQ(a->joints_rad_mm[0], 0.5);
  EXPECT_EQ(a->joints_rad_mm[5], -20.0);
  EXPECT_FALSE(a->tip_force_N);
  EXPECT_FALSE(ParseFkRow(""));
  EXPECT_FALSE(ParseFkRow("   "));
  EXPECT_FALSE(ParseFkRow("  # comment 1 2 3"));
}

TEST(FkRows, RejectsMalformedRowsWithAReason) {
  for (const char* bad : {"1 2 3 4 5", "1 2 3 4 5 6 7", "1 2 3 4 5 6 7 8", "1 2 3 4 5 6 7 8 9 10",
                          "1 2 3 4 5 6 7 8 nan", "1 2 x 4 5 6", "1 2 3 4 5 6abc", "nan 0 0 0 0 0",
                          "inf 0 0 0 0 0"}) {
    const auto r = ParseFkRow(bad);
    ASSERT_TRUE(r) << bad;
    EXPECT_FALSE(r->ok) << bad;
    EXPECT_FALSE(r->error.empty());
  }
  EXPECT_NE(ParseFkRow("1 2 x 4 5 6")->error.find("field 3"), std::string::npos);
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
  EXPECT_NE(err.str().find("rows.txt:3: expected 6 or 9 numbers, got 5"), std::string::npos) << err.str();
  EXPECT_NE(err.str().find("rows.txt:4: joints violate"), std::string::npos) << err.str();
  // Row k answers row k: good, placeholder, placeholder, good. The good ones are the
  // tip of the first reference row within 0.05 mm (a distance, as test_kinematics).
  std::istringstream res(out.str());
  std::string line;
  std::vector<std::string> rows;
  while (std::getline(res, line)) rows.push_back(line);
  ASSERT_EQ(rows.size(), 4u) << out.str();
  EXPECT_EQ(rows[1], kFkPlaceholderRow);
  EXPECT_EQ(rows[2], kFkPlaceholderRow);
  for (int k : {0, 3}) {
    std::istringstream r(rows[k]);
    double x, y, z, qw, qx, qy, qz;
    ASSERT_TRUE(r >> x >> y >> z >> qw >> qx >> qy >> qz) << rows[k];
    EXPECT_LE((Eigen::Vector3d(x, y, z) - Eigen::Vector3d(12.527, 0.0, 97.204)).norm(), 0.05);
    EXPECT_NEAR(qw * qw + qx * qx + qy * qy + qz * qz, 1.0, 1e-8);
  }
}

TEST(FkRows, NineNumbersAddATipForce) {
  const auto r = ParseFkRow("0 0 0 -40 -20 0 0.2 0 -0.1");
  ASSERT_TRUE(r && r->ok);
  ASSERT_TRUE(r->tip_force_N);
  EXPECT_EQ(*r->tip_force_N, Eigen::Vector3d(0.2, 0, -0.1));
}

// A 0.2 N push along base x at home: robot-notes.md's independent solver puts
// the tip at (13.6479, 0, 96.8876) mm (to 2 um, test_statics); a zero force
// changes nothing.
TEST(FkRows, LoadedRowsPrintTheLoadedTip) {
  const CtcrModel model;
  std::istringstream in(
      "0 0 0 -40 -20 0\n"
      "0 0 0 -40 -20 0 0 0 0\n"
      "0 0 0 -40 -20 0 0.2 0 0\n");
  std::ostringstream out, err;
  ASSERT_EQ(RunFk(model, in, "rows.txt", out, err), 0) << err.str();
  std::istringstream res(out.str());
  double p[3][7];
  for (auto& row : p)
    for (double& v : row) ASSERT_TRUE(res >> v);
  for (int k = 0; k < 7; ++k) EXPECT_EQ(p[0][k], p[1][k]);
  EXPECT_NEAR(p[2][0], 13.6479, 0.002);
  EXPECT_NEAR(p[2][1], 0.0, 0.002);
  EXPECT_NEAR(p[2][2], 96.8876, 0.002);
}

}  // namespace
}  // namespace ctcr::robot::tools
