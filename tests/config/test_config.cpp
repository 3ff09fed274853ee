// The configuration layer: defaults, ranges, types, unknown keys, messages.
#include "tools/config/config.h"

#include <gtest/gtest.h>

#include <cstdint>
#include <fstream>

namespace ctcr::config {
namespace {

struct Inner {
  double length_mm = 80.0;
  int samples = 10;
  template <class A> void Serialize(A& a) {
    a("length_mm", length_mm, 0.0, 500.0, "Tube length");
    a("samples", samples, 1, 1000, "Samples along the tube");
  }
};

struct Seeded {
  std::uint64_t seed = 0;
  long long offset = 0;
  template <class A> void Serialize(A& a) {
    a("seed", seed, 0.0, 18446744073709551615.0, "A seed");
    a("offset", offset, -9007199254740992.0, 9007199254740992.0, "Within +-2^53");
  }
};

struct Outer {
  bool enabled = true;
  std::string method = "dfsph";
  std::string name = "bowl";
  Inner inner;
  std::vector<Inner> more;
  std::array<double, 3> p_mm{0, 0, 0};
  double lo = 0.0, hi = 1.0;
  template <class A> void Serialize(A& a) {
    a("enabled", enabled, "Switch");
    a.Choice("method", method, {"dfsph", "pbf"}, "Pressure solver");
    a("name", name, "Name");
    a("inner", inner, "Nested");
    a("more", more, "List of nested");
    a("p_mm", p_mm, -100.0, 100.0, "A point");
    a("lo", lo, -10.0, 10.0, "Lower");
    a("hi", hi, -10.0, 10.0, "Upper");
  }
  std::string Check() const { return lo <= hi ? "" : "lo must not exceed hi"; }
};

std::string ErrorOf(const std::string& yaml) {
  try {
    LoadYamlString<Outer>(yaml, "plan.yaml");
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

// yaml-cpp keeps both entries of a repeated key and a lookup reads the first: a second
// `sim_time_cap_s:` was never checked. Both lines are named, at any depth.
TEST(Config, ADuplicateKeyIsRefusedNamingBothLines) {
  std::string e = ErrorOf("name: a\nenabled: true\nname: b\n");
  EXPECT_NE(e.find("plan.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("'name' appears twice"), std::string::npos) << e;
  EXPECT_NE(e.find("lines 1 and 3"), std::string::npos) << e;
  e = ErrorOf("more:\n  - {samples: 2}\n  - samples: 3\n    length_mm: 1\n    samples: 0\n");
  EXPECT_NE(e.find("lines 3 and 5"), std::string::npos) << e;
  EXPECT_NE(e.find("'samples'"), std::string::npos) << e;
  // The same key in two different maps is no duplicate.
  EXPECT_EQ(ErrorOf("inner: {samples: 2}\nmore: [{samples: 3}, {samples: 4}]\n"), "");
}

// A key that is a map or a list names no field: yaml-cpp threw YAML::TypedBadConversion
// ("bad conversion", no file) from the key lookup (fuzz_plan,
// tests/fuzz/crashes/plan-complex-key.yaml).
TEST(Config, AKeyThatIsNotAPlainNameIsRefusedNamingItsLine) {
  std::string e = ErrorOf("enabled: true\ninner:\n?   samples:\n      length_mm: 1\n");
  EXPECT_NE(e.find("plan.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("must be a plain name, not a map"), std::string::npos) << e;
  e = ErrorOf("? [a, b]\n: 1\n");
  EXPECT_NE(e.find("plan.yaml:1"), std::string::npos) << e;
  EXPECT_NE(e.find("not a list"), std::string::npos) << e;
  e = ErrorOf(": 1\n");
  EXPECT_NE(e.find("not empty"), std::string::npos) << e;
}

TEST(Config, NestingDeeperThanAnyKeyIsRefusedClearly) {
  std::string deep;
  for (int i = 0; i < 10000; ++i) deep += "[";
  for (int i = 0; i < 10000; ++i) deep += "]";
  std::string e = ErrorOf("more: " + deep + "\n");  // beyond yaml-cpp's own limit (2,000)
  EXPECT_NE(e.find("plan.yaml:1"), std::string::npos) << e;
  EXPECT_NE(e.find("nested deeper than"), std::string::npos) << e;
  std::string hundred;  // within yaml-cpp's limit, beyond ours (64)
  for (int i = 0; i < 100; ++i) hundred += "[";
  for (int i = 0; i < 100; ++i) hundred += "]";
  e = ErrorOf("more: " + hundred + "\n");
  EXPECT_NE(e.find("nested deeper than 64 levels"), std::string::npos) << e;
}

// Integers are read and bounded as integers: 2^53 + 1 became 2^53 through a double
// and passed a bound of 2^53.
TEST(Config, IntegersAreExact) {
  const Seeded big = LoadYamlString<Seeded>("seed: 9007199254740993\n", "plan.yaml");
  EXPECT_EQ(big.seed, 9007199254740993ULL);
  const Seeded top = LoadYamlString<Seeded>("seed: 9223372036854775807\n", "plan.yaml");
  EXPECT_EQ(top.seed, 9223372036854775807ULL);
  std::string e;
  try {
    LoadYamlString<Seeded>("offset: 9007199254740993\n", "plan.yaml");
  } catch (const std::invalid_argument& x) {
    e = x.what();
  }
  EXPECT_NE(e.find("value 9007199254740993 is out of range"), std::string::npos) << e;
  EXPECT_EQ(LoadYamlString<Seeded>("offset: -9007199254740992\n", "plan.yaml").offset,
            -9007199254740992LL);
}

TEST(Config, DefaultsSurviveAnEmptyDocument) {
  Outer o = LoadYamlString<Outer>("", "plan.yaml");
  EXPECT_TRUE(o.enabled);
  EXPECT_EQ(o.method, "dfsph");
  EXPECT_DOUBLE_EQ(o.inner.length_mm, 80.0);
}

TEST(Config, ReadsEveryFieldKind) {
  Outer o = LoadYamlString<Outer>(
      "enabled: false\nmethod: pbf\nname: terrain\ninner: {length_mm: 12.5, samples: 3}\n"
      "more: [{samples: 2}, {length_mm: 1}]\np_mm: [1, -2, 3.5]\n",
      "plan.yaml");
  EXPECT_FALSE(o.enabled);
  EXPECT_EQ(o.method, "pbf");
  EXPECT_EQ(o.name, "terrain");
  EXPECT_DOUBLE_EQ(o.inner.length_mm, 12.5);
  EXPECT_EQ(o.inner.samples, 3);
  ASSERT_EQ(o.more.size(), 2u);
  EXPECT_EQ(o.more[0].samples, 2);
  EXPECT_DOUBLE_EQ(o.more[1].length_mm, 1.0);
  EXPECT_DOUBLE_EQ(o.p_mm[2], 3.5);
}

TEST(Config, OutOfRangeNamesFileLineKeyValueAndRange) {
  std::string e = ErrorOf("name: x\ninner:\n  length_mm: 900\n");
  EXPECT_NE(e.find("plan.yaml:3"), std::string::npos) << e;
  EXPECT_NE(e.find("inner.length_mm"), std::string::npos) << e;
  EXPECT_NE(e.find("900"), std::string::npos) << e;
  EXPECT_NE(e.find("[0, 500]"), std::string::npos) << e;
}

TEST(Config, UnknownKeyIsRejectedWithTheAllowedKeys) {
  std::string e = ErrorOf("inner:\n  lenght_mm: 9\n");
  EXPECT_NE(e.find("inner.lenght_mm"), std::string::npos) << e;
  EXPECT_NE(e.find("unknown key"), std::string::npos) << e;
  EXPECT_NE(e.find("length_mm"), std::string::npos) << e;
}

TEST(Config, WrongTypesAreRejected) {
  EXPECT_NE(ErrorOf("inner: {length_mm: abc}").find("expected a number, got 'abc'"),
            std::string::npos);
  EXPECT_NE(ErrorOf("inner: {samples: 2.5}").find("expected an integer"), std::string::npos);
  EXPECT_NE(ErrorOf("enabled: maybe").find("expected true or false"), std::string::npos);
  EXPECT_NE(ErrorOf("inner: 5").find("expected a map"), std::string::npos);
  EXPECT_NE(ErrorOf("p_mm: [1, 2]").find("exactly 3"), std::string::npos);
  EXPECT_NE(ErrorOf("p_mm: [1, 2, 300]").find("p_mm[2]"), std::string::npos);
  EXPECT_NE(ErrorOf("more: [{samples: 0}]").find("more[0].samples"), std::string::npos);
}

TEST(Config, ChoiceListsTheAllowedNames) {
  std::string e = ErrorOf("method: sph");
  EXPECT_NE(e.find("'sph' is not one of: dfsph, pbf"), std::string::npos) << e;
}

TEST(Config, CrossFieldCheckRuns) {
  std::string e = ErrorOf("lo: 2\nhi: 1\n");
  EXPECT_NE(e.find("lo must not exceed hi"), std::string::npos) << e;
}

TEST(Config, SyntaxErrorAndMissingFileAreClear) {
  EXPECT_NE(ErrorOf("inner: [1, 2").find("plan.yaml"), std::string::npos);
  try {
    LoadYamlFile<Outer>("/nonexistent/plan.yaml");
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/plan.yaml"), std::string::npos);
  }
  // A folder (an include: naming one) ended in basic_filebuf::underflow.
  try {
    LoadYamlFile<Outer>(::testing::TempDir());
    FAIL();
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("is a folder, not a configuration file"),
              std::string::npos)
        << e.what();
  }
}

TEST(Config, LoadsASectionOfAFile) {
  const std::string path = ::testing::TempDir() + "/cfg_section.yaml";
  std::ofstream(path) << "other: 1\nouter:\n  name: abc\n";
  EXPECT_EQ(LoadYamlFile<Outer>(path, "outer").name, "abc");
  try {
    LoadYamlFile<Outer>(path, "missing");
    FAIL() << "a missing section must not load as defaults";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("missing"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST(Config, DescribeListsDefaultsRangesAndDescriptions) {
  auto rows = Describe<Outer>();
  bool found = false;
  for (const auto& r : rows)
    if (r.key_path == "inner.length_mm") {
      found = true;
      EXPECT_EQ(r.default_value, "80");
      EXPECT_EQ(r.range, "[0, 500]");
      EXPECT_EQ(r.description, "Tube length");
    }
  EXPECT_TRUE(found);
}

}  // namespace
}  // namespace ctcr::config
