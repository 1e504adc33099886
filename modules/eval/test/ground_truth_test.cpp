#include <gtest/gtest.h>

#include <cmath>

#include "skytrack/eval/ground_truth.hpp"
#include "test_util.hpp"

namespace skytrack::eval {
namespace fs = std::filesystem;
namespace {

void expect_box(const MaybeBox& b, double x, double y, double w, double h) {
  ASSERT_TRUE(b.has_value());
  EXPECT_DOUBLE_EQ(b->x, x);
  EXPECT_DOUBLE_EQ(b->y, y);
  EXPECT_DOUBLE_EQ(b->width, w);
  EXPECT_DOUBLE_EQ(b->height, h);
}

TEST(BoxText, CommaSeparatedKeepsCoordinatesExactly) {
  auto gt = parse_box_text("1,2,3,4\n722.5,308,41,60\n", "gt.txt");
  ASSERT_TRUE(gt.ok()) << gt.error().message;
  ASSERT_EQ(gt->frames(), 2);
  expect_box(gt->boxes[0], 1, 2, 3, 4);
  expect_box(gt->boxes[1], 722.5, 308, 41, 60);
  EXPECT_NE(gt->format.find("comma"), std::string::npos);
  EXPECT_EQ(gt->absent_frames(), 0);
}

TEST(BoxText, TabSpaceMixedCrlfBomAndNoFinalNewline) {
  auto tab = parse_box_text("227.16\t185.16\t13.68\t6.01\n229.15\t185.15\t14.7\t11.91", "tab.txt");
  ASSERT_TRUE(tab.ok()) << tab.error().message;
  expect_box(tab->boxes[1], 229.15, 185.15, 14.7, 11.91);
  EXPECT_NE(tab->format.find("tab"), std::string::npos);

  auto space = parse_box_text("  10 20   30 40  \n11 21 31 41\n\n\n", "space.txt");
  ASSERT_TRUE(space.ok()) << space.error().message;
  ASSERT_EQ(space->frames(), 2);
  expect_box(space->boxes[0], 10, 20, 30, 40);

  auto mixed = parse_box_text("\xEF\xBB\xBF" "205,151,17,50\r\n202, 150,\t19 ,49\r\n", "mixed.txt");
  ASSERT_TRUE(mixed.ok()) << mixed.error().message;
  ASSERT_EQ(mixed->frames(), 2);
  expect_box(mixed->boxes[0], 205, 151, 17, 50);
  expect_box(mixed->boxes[1], 202, 150, 19, 49);

  auto plus = parse_box_text("+1,-2,3e1,4.5E0\n", "plus.txt");
  ASSERT_TRUE(plus.ok()) << plus.error().message;
  expect_box(plus->boxes[0], 1, -2, 30, 4.5);  // negative x/y (partly outside the image) is kept
}

TEST(BoxText, NanZeroAndDegenerateBoxesAreAbsent) {
  auto gt = parse_box_text("1,2,3,4\nNaN,NaN,NaN,NaN\nnan,nan,nan,nan\n0,0,0,0\n5,5,0,7\n1,NaN,3,4\n6,7,8,9\n", "gt.txt");
  ASSERT_TRUE(gt.ok()) << gt.error().message;
  ASSERT_EQ(gt->frames(), 7);
  EXPECT_EQ(gt->absent_frames(), 5);
  EXPECT_TRUE(gt->boxes[0].has_value());
  for (int i = 1; i <= 5; ++i) EXPECT_FALSE(gt->boxes[i].has_value()) << "line " << i + 1;
  expect_box(gt->boxes[6], 6, 7, 8, 9);
  ASSERT_EQ(gt->notes.size(), 3u);  // all-zero, degenerate, partly-NaN each noted
}

TEST(BoxText, ErrorsNameFileAndLine) {
  auto bad = parse_box_text("1,2,3,4\n1,2,x,4\n", "seq/groundtruth_rect.txt");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("seq/groundtruth_rect.txt line 2"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("'x'"), std::string::npos);

  auto three = parse_box_text("1,2,3,4\n1,2,3,4\n1,2,3\n", "gt.txt");
  ASSERT_FALSE(three.ok());
  EXPECT_NE(three.error().message.find("line 3"), std::string::npos);
  EXPECT_NE(three.error().message.find("got 3"), std::string::npos);

  auto vot = parse_box_text("1,2,3,4,5,6,7,8\n", "groundtruth.txt");
  ASSERT_FALSE(vot.ok());
  EXPECT_EQ(vot.error().code, ErrorCode::kUnsupported);
  EXPECT_NE(vot.error().message.find("polygon"), std::string::npos);

  auto hole = parse_box_text("1,2,3,4\n\n1,2,3,4\n", "gt.txt");
  ASSERT_FALSE(hole.ok());
  EXPECT_NE(hole.error().message.find("line 2 is empty"), std::string::npos);

  auto gap = parse_box_text("1,2,3,4\n1,,2,3,4\n", "gt.txt");
  ASSERT_FALSE(gap.ok());
  EXPECT_NE(gap.error().message.find("line 2 has an empty value"), std::string::npos) << gap.error().message;
  EXPECT_FALSE(parse_box_text(",1,2,3,4\n", "gt.txt").ok());
  EXPECT_TRUE(parse_box_text("1,2,3,4,\n", "gt.txt").ok());  // a trailing comma is tolerated

  auto inf = parse_box_text("1,2,inf,4\n", "gt.txt");
  ASSERT_FALSE(inf.ok());

  EXPECT_FALSE(parse_box_text("", "empty.txt").ok());
  EXPECT_FALSE(parse_box_text("\n\n", "blank.txt").ok());
}

TEST(AntiUavJson, ExistFlagsAndEmptyRects) {
  const std::string text = R"({"exist": [1, 0, 1, 0, 1], "gt_rect": [[10, 20, 30, 40], [], [11.5, 21, 30, 40], [5, 5, 10, 10], []]})";
  auto gt = parse_antiuav_json(text, "IR_label.json");
  ASSERT_TRUE(gt.ok()) << gt.error().message;
  ASSERT_EQ(gt->frames(), 5);
  expect_box(gt->boxes[0], 10, 20, 30, 40);
  EXPECT_FALSE(gt->boxes[1].has_value());
  expect_box(gt->boxes[2], 11.5, 21, 30, 40);
  EXPECT_FALSE(gt->boxes[3].has_value());  // exist = 0 wins over a box
  EXPECT_FALSE(gt->boxes[4].has_value());  // exist = 1 with [] is absent, and noted
  EXPECT_EQ(gt->absent_frames(), 3);
  EXPECT_EQ(gt->notes.size(), 2u);
  EXPECT_NE(gt->format.find("Anti-UAV"), std::string::npos);

  auto rect_only = parse_antiuav_json(R"({"gt_rect": [[1,2,3,4], [], [0,0,0,0]]})", "visible.json");
  ASSERT_TRUE(rect_only.ok()) << rect_only.error().message;
  EXPECT_EQ(rect_only->absent_frames(), 2);
}

TEST(AntiUavJson, Errors) {
  auto syntax = parse_antiuav_json("{\n\"exist\": [1,\n\"gt_rect\": ]\n}", "IR_label.json");
  ASSERT_FALSE(syntax.ok());
  EXPECT_NE(syntax.error().message.find("IR_label.json line 3"), std::string::npos) << syntax.error().message;

  auto lengths = parse_antiuav_json(R"({"exist": [1], "gt_rect": [[1,2,3,4],[1,2,3,4]]})", "IR_label.json");
  ASSERT_FALSE(lengths.ok());
  EXPECT_NE(lengths.error().message.find("\"exist\" has 1 entries"), std::string::npos);

  auto three = parse_antiuav_json(R"({"exist": [1, 1], "gt_rect": [[1,2,3,4],[1,2,3]]})", "IR_label.json");
  ASSERT_FALSE(three.ok());
  EXPECT_NE(three.error().message.find("frame 1"), std::string::npos);

  EXPECT_FALSE(parse_antiuav_json(R"({"res": []})", "x.json").ok());
  EXPECT_FALSE(parse_antiuav_json(R"({"exist": [2], "gt_rect": [[1,2,3,4]]})", "x.json").ok());

  // A number beyond a double's range was an escaping exception (found by fuzz/ground_truth_fuzz.cpp).
  auto huge = parse_antiuav_json(R"({"gt_rect": [[62, 2888e8888, 15, 10]]})", "IR_label.json");
  ASSERT_FALSE(huge.ok());
  EXPECT_NE(huge.error().message.find("out of range"), std::string::npos) << huge.error().message;
}

TEST(Flags, LasotOneLineAndGot10kOnePerLine) {
  auto lasot = parse_flags("0,0,1,1,0\n", "full_occlusion.txt");
  ASSERT_TRUE(lasot.ok()) << lasot.error().message;
  EXPECT_EQ(*lasot, (std::vector<bool>{false, false, true, true, false}));
  auto got = parse_flags("0\n1\n0\n", "absence.label");
  ASSERT_TRUE(got.ok()) << got.error().message;
  EXPECT_EQ(*got, (std::vector<bool>{false, true, false}));
  auto bad = parse_flags("0\n2\n", "absence.label");
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("absence.label line 2"), std::string::npos);
}

TEST(Flags, ApplyMarksAbsentAndChecksLength) {
  auto gt = parse_box_text("1,1,2,2\n1,1,2,2\n1,1,2,2\n", "groundtruth.txt");
  ASSERT_TRUE(gt.ok());
  ASSERT_TRUE(apply_absence_flags(*gt, {false, true, false}, "out_of_view.txt").ok());
  EXPECT_EQ(gt->absent_frames(), 1);
  EXPECT_FALSE(gt->boxes[1].has_value());
  const Status mismatch = apply_absence_flags(*gt, {false, true}, "out_of_view.txt");
  ASSERT_FALSE(mismatch.ok());
  EXPECT_NE(mismatch.error().message.find("has 2 flags"), std::string::npos);
}

TEST(Files, MissingFileIsNamed) {
  auto gt = load_box_text_file("/nonexistent/groundtruth_rect.txt");
  ASSERT_FALSE(gt.ok());
  EXPECT_EQ(gt.error().code, ErrorCode::kNotFound);
  EXPECT_NE(gt.error().message.find("/nonexistent/groundtruth_rect.txt"), std::string::npos);
  test::TempDir dir("gtfile");
  test::write_text(dir.path() / "IR_label.json", R"({"exist":[1],"gt_rect":[[1,2,3,4]]})");
  auto json = load_antiuav_json_file((dir.path() / "IR_label.json").string());
  ASSERT_TRUE(json.ok()) << json.error().message;
  EXPECT_EQ(json->file, (dir.path() / "IR_label.json").string());
}

}  // namespace
}  // namespace skytrack::eval
