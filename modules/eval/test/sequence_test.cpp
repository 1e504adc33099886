#include <gtest/gtest.h>

#include <map>
#include <sstream>

#include <opencv2/videoio.hpp>

#include "skytrack/eval/sequence.hpp"
#include "test_util.hpp"

namespace skytrack::eval {
namespace fs = std::filesystem;
namespace {

using test::TempDir;
using test::write_plain_frames;
using test::write_text;

std::string boxes(int n) {
  std::string s;
  for (int i = 0; i < n; ++i) s += "1,2,10,8\n";
  return s;
}

std::vector<std::string> names(const Discovery& d) {
  std::vector<std::string> out;
  for (const auto& s : d.sequences) out.push_back(s.name);
  return out;
}

TEST(Discover, OneSequenceFolder) {
  TempDir dir("disc_one");
  const auto seq = dir.path() / "bird1";
  write_plain_frames(seq / "img", 3);
  write_text(seq / "groundtruth_rect.txt", boxes(3));
  auto d = discover_sequences(seq.string());
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->sequences.size(), 1u);
  EXPECT_EQ(d->sequences[0].name, "bird1");
  EXPECT_EQ(d->sequences[0].frames, (seq / "img").string());
  EXPECT_EQ(d->sequences[0].format, GroundTruthFormat::kBoxText);
}

TEST(Discover, FolderOfDatasetsNamesAreRelativePaths) {
  TempDir dir("disc_tree");
  for (const char* s : {"uav/person9", "uav/car16_1", "otb/Crossing"}) {
    write_plain_frames(dir.path() / s / "img", 2);
    write_text(dir.path() / s / "groundtruth_rect.txt", boxes(2));
  }
  write_text(dir.path() / "README.md", "not a sequence");
  fs::create_directories(dir.path() / ".hidden" / "x");
  write_text(dir.path() / ".hidden" / "x" / "groundtruth_rect.txt", boxes(1));
  auto d = discover_sequences(dir.str());
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(names(*d), (std::vector<std::string>{"otb/Crossing", "uav/car16_1", "uav/person9"}));
  EXPECT_TRUE(d->problems.empty());
  auto uav = discover_sequences((dir.path() / "uav").string());
  ASSERT_TRUE(uav.ok());
  EXPECT_EQ(names(*uav), (std::vector<std::string>{"car16_1", "person9"}));
  EXPECT_EQ(filter_sequences(d->sequences, {"person", "Cross"}).size(), 2u);
  EXPECT_EQ(filter_sequences(d->sequences, {}).size(), 3u);
}

TEST(Discover, OtbMultiTargetChoosesAndNames) {
  TempDir dir("disc_multi");
  write_plain_frames(dir.path() / "Jogging" / "img", 2);
  write_text(dir.path() / "Jogging" / "groundtruth_rect.1.txt", "1,1,5,5\n2,2,5,5\n");
  write_text(dir.path() / "Jogging" / "groundtruth_rect.2.txt", "9,9,5,5\n9,9,5,5\n");
  write_text(dir.path() / "Jogging" / "groundtruth_rect.txt", "1,1,5,5\n2,2,5,5\n");
  write_plain_frames(dir.path() / "Skating2" / "img", 2);
  write_text(dir.path() / "Skating2" / "groundtruth_rect.2.txt", "9,9,5,5\n9,9,5,5\n");
  write_text(dir.path() / "Skating2" / "groundtruth_rect.1.txt", "3,3,5,5\n4,4,5,5\n");
  auto d = discover_sequences(dir.str());
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->sequences.size(), 2u);
  const auto& jog = d->sequences[0];
  EXPECT_EQ(jog.format, GroundTruthFormat::kOtbMultiTarget);
  EXPECT_EQ(fs::path(jog.gt_file).filename(), "groundtruth_rect.txt");
  ASSERT_EQ(jog.notes.size(), 1u);
  EXPECT_NE(jog.notes[0].find("identical to groundtruth_rect.1.txt"), std::string::npos) << jog.notes[0];
  const auto& sk = d->sequences[1];
  EXPECT_EQ(fs::path(sk.gt_file).filename(), "groundtruth_rect.1.txt");
  EXPECT_NE(sk.notes[0].find("target 1"), std::string::npos);
  auto gt = load_ground_truth(sk);
  ASSERT_TRUE(gt.ok());
  EXPECT_DOUBLE_EQ(gt->boxes[0]->x, 3);
  ASSERT_FALSE(gt->notes.empty());
  EXPECT_NE(gt->notes[0].find("multi-target"), std::string::npos);  // the choice reaches the report
}

TEST(Discover, AntiUavJsonWithModalities) {
  TempDir dir("disc_antiuav");
  const std::string label = R"({"exist":[1,0,1],"gt_rect":[[1,2,3,4],[],[2,3,3,4]]})";
  // Anti-UAV-410 layout: frames next to IR_label.json.
  write_plain_frames(dir.path() / "antiuav410" / "seq1", 3);
  write_text(dir.path() / "antiuav410" / "seq1" / "IR_label.json", label);
  // CVPR 2020 challenge layout: IR/ and visible/ folders with their labels.
  write_plain_frames(dir.path() / "challenge" / "seq2" / "IR", 3);
  write_plain_frames(dir.path() / "challenge" / "seq2" / "visible", 3);
  write_text(dir.path() / "challenge" / "seq2" / "IR_label.json", label);
  write_text(dir.path() / "challenge" / "seq2" / "visible.json", label);
  auto d = discover_sequences(dir.str());
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_EQ(names(*d), (std::vector<std::string>{"antiuav410/seq1", "challenge/seq2/IR", "challenge/seq2/visible"}));
  for (const auto& s : d->sequences) EXPECT_EQ(s.format, GroundTruthFormat::kAntiUavJson);
  EXPECT_EQ(d->sequences[2].frames, (dir.path() / "challenge" / "seq2" / "visible").string());
  auto seq = load_sequence(d->sequences[0]);
  ASSERT_TRUE(seq.ok()) << seq.error().message;
  EXPECT_EQ(seq->gt.absent_frames(), 1);
}

TEST(Discover, LasotAndGot10kFlags) {
  TempDir dir("disc_flags");
  write_plain_frames(dir.path() / "lasot" / "airplane-1" / "img", 4);
  write_text(dir.path() / "lasot" / "airplane-1" / "groundtruth.txt", boxes(4));
  write_text(dir.path() / "lasot" / "airplane-1" / "full_occlusion.txt", "0,1,0,0");
  write_text(dir.path() / "lasot" / "airplane-1" / "out_of_view.txt", "0,0,0,1\n");
  write_plain_frames(dir.path() / "got10k" / "GOT-10k_Val_000001", 3);
  write_text(dir.path() / "got10k" / "GOT-10k_Val_000001" / "groundtruth.txt", boxes(3));
  write_text(dir.path() / "got10k" / "GOT-10k_Val_000001" / "absence.label", "0\n0\n1\n");
  auto d = discover_sequences(dir.str());
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->sequences.size(), 2u);
  const auto& got = d->sequences[0];
  const auto& lasot = d->sequences[1];
  EXPECT_EQ(got.format, GroundTruthFormat::kGot10k);
  EXPECT_EQ(got.frames, (dir.path() / "got10k" / "GOT-10k_Val_000001").string());  // images directly in the folder
  EXPECT_EQ(lasot.format, GroundTruthFormat::kLasot);
  auto lg = load_ground_truth(lasot);
  ASSERT_TRUE(lg.ok()) << lg.error().message;
  EXPECT_EQ(lg->absent_frames(), 2);
  EXPECT_FALSE(lg->boxes[1].has_value());
  EXPECT_FALSE(lg->boxes[3].has_value());
  auto gg = load_ground_truth(got);
  ASSERT_TRUE(gg.ok()) << gg.error().message;
  EXPECT_EQ(gg->absent_frames(), 1);
  EXPECT_FALSE(gg->boxes[2].has_value());
  // Flags of the wrong length name both files.
  write_text(dir.path() / "got10k" / "GOT-10k_Val_000001" / "absence.label", "0\n0\n");
  auto bad = load_ground_truth(got);
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("absence.label has 2 flags"), std::string::npos) << bad.error().message;
}

TEST(Discover, ProblemsAndErrors) {
  TempDir dir("disc_problems");
  write_text(dir.path() / "noframes" / "groundtruth_rect.txt", boxes(2));
  write_plain_frames(dir.path() / "ok" / "img", 2);
  write_text(dir.path() / "ok" / "groundtruth_rect.txt", boxes(2));
  auto d = discover_sequences(dir.str());
  ASSERT_TRUE(d.ok()) << d.error().message;
  ASSERT_EQ(d->sequences.size(), 1u);
  ASSERT_EQ(d->problems.size(), 1u);
  EXPECT_EQ(d->problems[0].name, "noframes");
  EXPECT_NE(d->problems[0].message.find("no frames found"), std::string::npos);

  EXPECT_EQ(discover_sequences("/nonexistent/dataset").error().code, ErrorCode::kNotFound);
  TempDir empty("disc_empty");
  write_plain_frames(empty.path() / "img", 2);  // frames without ground truth are not a sequence
  auto none = discover_sequences(empty.str());
  ASSERT_FALSE(none.ok());
  EXPECT_NE(none.error().message.find("no sequences found"), std::string::npos);
  write_text(empty.path() / "file.txt", "x");
  EXPECT_EQ(discover_sequences((empty.path() / "file.txt").string()).error().code, ErrorCode::kInvalidArgument);
}

TEST(Frames, NaturalOrder) {
  TempDir dir("frames_order");
  for (const char* n : {"10.jpg", "2.jpg", "1.jpg", "frame_9.png", "frame_10.png"})
    cv::imwrite((dir.path() / n).string(), cv::Mat(4, 4, CV_8UC3, cv::Scalar::all(1)));
  auto files = list_frame_files(dir.str());
  ASSERT_TRUE(files.ok());
  std::vector<std::string> got;
  for (const auto& f : *files) got.push_back(fs::path(f).filename().string());
  EXPECT_EQ(got, (std::vector<std::string>{"1.jpg", "2.jpg", "10.jpg", "frame_9.png", "frame_10.png"}));
}

SequenceSpec spec_for(const fs::path& dir) {
  auto d = discover_sequences(dir.string());
  EXPECT_TRUE(d.ok());
  EXPECT_EQ(d->sequences.size(), 1u);
  return d->sequences.at(0);
}

TEST(LoadSequence, DecodesFramesAndTruncates) {
  TempDir dir("load_ok");
  write_plain_frames(dir.path() / "img", 5, 32, 24);
  write_text(dir.path() / "groundtruth_rect.txt", boxes(5));
  auto seq = load_sequence(spec_for(dir.path()));
  ASSERT_TRUE(seq.ok()) << seq.error().message;
  EXPECT_EQ(seq->frames.size(), 5u);
  EXPECT_EQ(seq->size, cv::Size(32, 24));
  EXPECT_EQ(seq->frames[0].type(), CV_8UC3);
  EXPECT_EQ(seq->frame_names[4], "0005.jpg");
  EXPECT_GT(seq->decode_ms, 0.0);
  auto cut = load_sequence(spec_for(dir.path()), 3);
  ASSERT_TRUE(cut.ok());
  EXPECT_EQ(cut->frames.size(), 3u);
  EXPECT_EQ(cut->gt.frames(), 3);
  EXPECT_EQ(cut->total_frames, 5);
}

TEST(LoadSequence, GroundTruthShorterOrLongerThanFrames) {
  TempDir dir("load_len");
  write_plain_frames(dir.path() / "img", 5);
  write_text(dir.path() / "groundtruth_rect.txt", boxes(4));
  auto shorter = load_sequence(spec_for(dir.path()));
  ASSERT_FALSE(shorter.ok());
  EXPECT_NE(shorter.error().message.find("groundtruth_rect.txt has 4 boxes"), std::string::npos) << shorter.error().message;
  EXPECT_NE(shorter.error().message.find("has 5 frames"), std::string::npos);
  EXPECT_NE(shorter.error().message.find("shorter"), std::string::npos);
  write_text(dir.path() / "groundtruth_rect.txt", boxes(6));
  auto longer = load_sequence(spec_for(dir.path()), 2);  // checked even when truncating
  ASSERT_FALSE(longer.ok());
  EXPECT_NE(longer.error().message.find("longer"), std::string::npos);
}

TEST(LoadSequence, CorruptFrameAndSizeChangeNameTheFrame) {
  TempDir dir("load_corrupt");
  write_plain_frames(dir.path() / "img", 4);
  write_text(dir.path() / "groundtruth_rect.txt", boxes(4));
  write_text(dir.path() / "img" / "0003.jpg", "\xFF\xD8\xFF garbage, not a JPEG");
  auto bad = load_sequence(spec_for(dir.path()));
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.error().message.find("0003.jpg (frame 2)"), std::string::npos) << bad.error().message;
  EXPECT_NE(bad.error().message.find("cannot decode"), std::string::npos);

  cv::imwrite((dir.path() / "img" / "0003.jpg").string(), cv::Mat(10, 10, CV_8UC3, cv::Scalar::all(0)));
  auto size = load_sequence(spec_for(dir.path()));
  ASSERT_FALSE(size.ok());
  EXPECT_NE(size.error().message.find("frame is 10x10"), std::string::npos) << size.error().message;

  write_text(dir.path() / "groundtruth_rect.txt", "1,2,3,4\n1,2,3\n1,2,3,4\n1,2,3,4\n");
  auto gt = load_sequence(spec_for(dir.path()));
  ASSERT_FALSE(gt.ok());
  EXPECT_NE(gt.error().message.find("groundtruth_rect.txt line 2"), std::string::npos);
}

void write_avi(const fs::path& path, int n) {
  cv::VideoWriter w(path.string(), cv::VideoWriter::fourcc('M', 'J', 'P', 'G'), 10.0, cv::Size(32, 24));
  ASSERT_TRUE(w.isOpened()) << path;
  for (int i = 0; i < n; ++i) w.write(cv::Mat(24, 32, CV_8UC3, cv::Scalar::all(20 * i)));
}

TEST(LoadSequence, VideoFramesWhenTheFolderHasNoImages) {
  TempDir dir("load_video");
  write_avi(dir.path() / "clip.avi", 5);
  write_text(dir.path() / "groundtruth_rect.txt", boxes(5));
  const SequenceSpec spec = spec_for(dir.path());
  EXPECT_TRUE(spec.frames_are_video);
  auto seq = load_sequence(spec);
  ASSERT_TRUE(seq.ok()) << seq.error().message;
  EXPECT_EQ(seq->frames.size(), 5u);
  EXPECT_EQ(seq->size, cv::Size(32, 24));
  auto cut = load_sequence(spec, 2);
  ASSERT_TRUE(cut.ok());
  EXPECT_EQ(cut->frames.size(), 2u);
  write_text(dir.path() / "groundtruth_rect.txt", boxes(4));
  auto longer_video = load_sequence(spec_for(dir.path()));
  ASSERT_FALSE(longer_video.ok());
  EXPECT_NE(longer_video.error().message.find("has 4 boxes but"), std::string::npos) << longer_video.error().message;

  // Anti-UAV: IR.avi next to IR_label.json.
  TempDir au("load_video_antiuav");
  write_avi(au.path() / "IR.avi", 3);
  write_text(au.path() / "IR_label.json", R"({"exist":[1,1,0],"gt_rect":[[1,2,3,4],[1,2,3,4],[]]})");
  const SequenceSpec ir = spec_for(au.path());
  EXPECT_EQ(fs::path(ir.frames).filename(), "IR.avi");
  auto irs = load_sequence(ir);
  ASSERT_TRUE(irs.ok()) << irs.error().message;
  EXPECT_EQ(irs->gt.absent_frames(), 1);
}

TEST(LoadSequence, TheShippedFixtureClip) {
  const fs::path fixture = fs::path(SKYTRACK_SOURCE_DIR) / "data" / "fixtures" / "halmstad_V_DRONE_001";
  if (!fs::is_directory(fixture)) GTEST_SKIP() << fixture << " is absent";
  const SequenceSpec spec = spec_for(fixture);
  EXPECT_EQ(spec.name, "halmstad_V_DRONE_001");
  auto seq = load_sequence(spec);
  ASSERT_TRUE(seq.ok()) << seq.error().message;
  EXPECT_EQ(seq->frames.size(), 301u);
  EXPECT_EQ(seq->size, cv::Size(640, 512));
}

// The shared datasets: every sequence is found and its ground truth matches the frames (INDEX.tsv).
TEST(SharedDatasets, AllSequencesParseAndMatchTheIndex) {
  const fs::path root = fs::path(SKYTRACK_SOURCE_DIR) / ".." / "shared" / "datasets";
  if (!fs::is_directory(root)) GTEST_SKIP() << root << " is absent: shared datasets not available on this machine";
  std::map<std::string, std::pair<int, int>> index;  // name -> frames, absent
  std::ifstream in(root / "INDEX.tsv");
  std::string line;
  std::getline(in, line);
  while (std::getline(in, line)) {
    std::istringstream ss(line);
    std::string dataset, sequence, frames, gt_lines, absent;
    std::getline(ss, dataset, '\t');
    std::getline(ss, sequence, '\t');
    std::getline(ss, frames, '\t');
    std::getline(ss, gt_lines, '\t');
    std::getline(ss, absent, '\t');
    index[dataset + "/" + sequence] = {std::stoi(frames), std::stoi(absent)};
  }
  ASSERT_EQ(index.size(), 15u);
  auto d = discover_sequences(root.string());
  ASSERT_TRUE(d.ok()) << d.error().message;
  EXPECT_TRUE(d->problems.empty());
  ASSERT_EQ(d->sequences.size(), index.size());
  for (const auto& s : d->sequences) {
    ASSERT_TRUE(index.count(s.name)) << s.name;
    auto gt = load_ground_truth(s);
    ASSERT_TRUE(gt.ok()) << gt.error().message;
    auto files = list_frame_files(s.frames);
    ASSERT_TRUE(files.ok());
    EXPECT_EQ(gt->frames(), index[s.name].first) << s.name;
    EXPECT_EQ(static_cast<int>(files->size()), index[s.name].first) << s.name;
    EXPECT_EQ(gt->absent_frames(), index[s.name].second) << s.name;
    EXPECT_TRUE(gt->boxes[0].has_value()) << s.name;
    if (s.name == "otb/Jogging") {
      EXPECT_EQ(s.format, GroundTruthFormat::kOtbMultiTarget);
      EXPECT_EQ(fs::path(s.gt_file).filename(), "groundtruth_rect.txt");
    }
  }
}

}  // namespace
}  // namespace skytrack::eval
