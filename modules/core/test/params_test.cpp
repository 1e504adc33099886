#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "skytrack/core/params.hpp"

namespace skytrack {
namespace {

enum class Mode { kFast, kSlow };

struct Inner {
  int count = 3;  // test
  template <class V> void visit(V& v) { v.field("count", count, 0, 10); }
};

struct Demo {
  double threshold = 0.17;  // test
  bool enabled = true;      // test
  std::string name = "kcf"; // test
  Mode mode = Mode::kFast;  // test
  std::vector<double> scales{1.0};  // test
  Inner inner;
  template <class V> void visit(V& v) {
    v.field("threshold", threshold, 0.0, 1.0);
    v.field("enabled", enabled);
    v.field("name", name);
    v.choice("mode", mode, {{"fast", Mode::kFast}, {"slow", Mode::kSlow}});
    v.field("scales", scales, 0.1, 10.0);
    v.section("inner", inner);
  }
};

TEST(Params, DefaultsWhenEmpty) {
  auto p = load_params<Demo>(YAML::Node(), "none");
  ASSERT_TRUE(p.ok());
  EXPECT_DOUBLE_EQ(p->threshold, 0.17);
  EXPECT_EQ(p->inner.count, 3);
}

TEST(Params, ReadsEveryKind) {
  auto p = load_params<Demo>(YAML::Load("{threshold: 0.3, enabled: false, name: x, mode: slow, scales: [0.5, 2], inner: {count: 7}}"), "t");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_DOUBLE_EQ(p->threshold, 0.3);
  EXPECT_FALSE(p->enabled);
  EXPECT_EQ(p->name, "x");
  EXPECT_EQ(p->mode, Mode::kSlow);
  EXPECT_EQ(p->scales.size(), 2u);
  EXPECT_EQ(p->inner.count, 7);
}

TEST(Params, OutOfRangeNamesSourceKeyAndRange) {
  auto p = load_params<Demo>(YAML::Load("{threshold: 1.5}"), "cfg.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("cfg.yaml"), std::string::npos);
  EXPECT_NE(p.error().message.find("threshold"), std::string::npos);
  EXPECT_NE(p.error().message.find("[0, 1]"), std::string::npos);
}

TEST(Params, NestedErrorsHaveFullPath) {
  auto p = load_params<Demo>(YAML::Load("{inner: {count: 99}}"), "cfg.yaml");
  ASSERT_FALSE(p.ok());
  EXPECT_NE(p.error().message.find("inner.count"), std::string::npos);
}

TEST(Params, UnknownKeyAndWrongTypeAndBadChoice) {
  auto p = load_params<Demo>(YAML::Load("{thresold: 0.2, enabled: maybe, mode: medium}"), "cfg.yaml");
  ASSERT_FALSE(p.ok());
  const auto& m = p.error().message;
  EXPECT_NE(m.find("unknown key 'thresold'"), std::string::npos) << m;
  EXPECT_NE(m.find("enabled"), std::string::npos) << m;
  EXPECT_NE(m.find("'medium' is not one of: fast, slow"), std::string::npos) << m;
}

TEST(Params, AKeyThatIsAListOrAMapIsAnErrorNotAnException) {
  // yaml-cpp throws converting such a key to a string; found by fuzz/scenario_yaml_fuzz.cpp.
  auto p = load_params<Demo>(YAML::Load("{[a, b]: 1, inner: {{x: 1}: 2}}"), "cfg.yaml");
  ASSERT_FALSE(p.ok());
  const auto& m = p.error().message;
  EXPECT_NE(m.find("a key at the top level is a list or a map"), std::string::npos) << m;
  EXPECT_NE(m.find("a key under 'inner' is a list or a map"), std::string::npos) << m;
}

TEST(Params, DumpRoundTrips) {
  Demo d;
  d.threshold = 0.42;
  d.mode = Mode::kSlow;
  auto p = load_params<Demo>(dump_params(d), "dump");
  ASSERT_TRUE(p.ok()) << p.error().message;
  EXPECT_DOUBLE_EQ(p->threshold, 0.42);
  EXPECT_EQ(p->mode, Mode::kSlow);
}

TEST(Params, FileErrorsNameTheFileAndLine) {
  const auto dir = std::filesystem::temp_directory_path() / "skytrack_params_test";
  std::filesystem::create_directories(dir);
  const auto bad = (dir / "bad.yaml").string();
  std::ofstream(bad) << "a: 1\nb: [1, 2\n";
  auto r = load_params_file<Demo>(bad);
  ASSERT_FALSE(r.ok());
  EXPECT_NE(r.error().message.find("bad.yaml"), std::string::npos);
  EXPECT_NE(r.error().message.find("line"), std::string::npos);
  auto missing = load_params_file<Demo>((dir / "nope.yaml").string());
  ASSERT_FALSE(missing.ok());
  EXPECT_EQ(missing.error().code, ErrorCode::kNotFound);
  const auto good = (dir / "good.yaml").string();
  std::ofstream(good) << "tracker:\n  kcf:\n    threshold: 0.25\n";
  auto sub = load_params_file<Demo>(good, "tracker.kcf");
  ASSERT_TRUE(sub.ok()) << sub.error().message;
  EXPECT_DOUBLE_EQ(sub->threshold, 0.25);
}

}  // namespace
}  // namespace skytrack
