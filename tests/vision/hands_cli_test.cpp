// mimi hands through the executable: an image, a video with its features CSV, and bad input.
#include <gtest/gtest.h>

#include <fstream>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <vector>

#include "support/csv_table.h"
#include "support/run_mimi.h"
#include "vision_test_data.h"

namespace mimi::vision {
namespace {

using mimi::testing::count_lines;
using mimi::testing::run_mimi;

std::string models_flag() {
  return " --models " + testing::models_dir().string();
}

TEST(HandsCli, ImageReportsOneHand) {
  SKIP_WITHOUT_HAND_DATA();
  const auto annotated = mimi::testing::scratch_dir("hands_cli_image") / "annotated.png";
  const auto r = run_mimi("hands --image " + testing::palm_photo().string() + models_flag() +
                          " --json --annotate " + annotated.string());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(count_lines(r.out), 1);
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["hands"], 1);
  EXPECT_GT(j["palm_score"].get<double>(), 0.9);
  EXPECT_GT(j["presence"].get<double>(), 0.9);
  ASSERT_EQ(j["landmarks"].size(), 21u);
  for (const auto& p : j["landmarks"]) {
    ASSERT_EQ(p.size(), 3u);
    EXPECT_GE(p[0].get<double>(), 0.0);
    EXPECT_LT(p[0].get<double>(), 224.0);
  }
  ASSERT_EQ(j["distances"].size(), 4u);
  EXPECT_LT(j["distances"][0].get<double>(), j["distances"][3].get<double>());
  EXPECT_EQ(cv::imread(annotated.string()).size(), cv::Size(224, 224));

  // Plain output, the full models.
  const auto full =
      run_mimi("hands --full --image " + testing::palm_photo().string() + models_flag());
  ASSERT_EQ(full.status, 0) << full.err;
  EXPECT_NE(full.out.find("hands: 1"), std::string::npos) << full.out;
}

TEST(HandsCli, VideoWritesPerFrameFeatures) {
  SKIP_WITHOUT_HAND_DATA();
  const auto dir = mimi::testing::scratch_dir("hands_cli_video");
  ASSERT_TRUE(testing::write_synthetic_video(dir / "hand.avi", 20));
  const auto csv = dir / "features.csv";
  const auto r = run_mimi("hands --video " + (dir / "hand.avi").string() + models_flag() +
                          " --out " + csv.string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  EXPECT_EQ(j["frames"], 20);
  EXPECT_EQ(j["frames_with_hand"], 20);
  EXPECT_LE(j["palm_detections"].get<int>(), 2);
  EXPECT_GT(j["fps"].get<double>(), 0.0);
  EXPECT_NEAR(j["video_fps"].get<double>(), 30.0, 1e-6);

  const auto table = mimi::testing::read_csv(csv);
  ASSERT_EQ(table.rows.size(), 20u);
  ASSERT_EQ(table.header.size(), 4u + 8u + 63u);
  EXPECT_EQ(table.header[4], "dist_4_8");
  EXPECT_EQ(table.header[8], "norm_4_8");
  EXPECT_EQ(table.header.back(), "z20");
  for (const auto& row : table.rows) {
    EXPECT_EQ(row[table.column("hand")], "1");
    for (const char* n : {"norm_4_8", "norm_4_12", "norm_4_16", "norm_4_20"}) {
      const double v = std::stod(row[table.column(n)]);
      EXPECT_GE(v, -1.0);
      EXPECT_LE(v, 1.0);
    }
  }
  EXPECT_EQ(table.rows[3][table.column("frame")], "3");
  EXPECT_NEAR(std::stod(table.rows[3][table.column("time")]), 0.1, 1e-6);
}

TEST(HandsCli, BadInputIsOneLineAndExit2) {
  const auto dir = mimi::testing::scratch_dir("hands_cli_bad");
  std::ofstream(dir / "text.jpg") << "not an image";
  std::ofstream(dir / "text.avi") << "not a video";
  // A header of 60000 x 60000 pixels: more than OpenCV reads (it asserted: status 1).
  std::ofstream(dir / "huge.pgm") << "P5\n60000 60000\n255\n" << std::string(64, '\0');
  // A PNG cut short: libpng said so on stderr itself, a second line.
  std::vector<unsigned char> png;
  cv::imencode(".png", cv::Mat(64, 64, CV_8UC3, cv::Scalar(10, 200, 30)), png);
  std::ofstream(dir / "cut.png", std::ios::binary)
      .write(reinterpret_cast<const char*>(png.data()),
             static_cast<std::streamsize>(png.size() / 2));
  const std::string photo = std::filesystem::exists(testing::palm_photo())
                                ? testing::palm_photo().string()
                                : (dir / "text.jpg").string();
  const std::vector<std::pair<std::string, std::string>> cases = {
      {"hands", "exactly one of --image"},
      {"hands --image a.jpg --video b.avi", "exactly one of --image"},
      {"hands --image " + (dir / "none.jpg").string(), "no such file"},
      {"hands --video " + (dir / "none.avi").string(), "no such file"},
      {"hands --image " + (dir / "text.jpg").string(), "not an image"},
      {"hands --image " + (dir / "huge.pgm").string(), "larger than the 2^30 pixels"},
      {"hands --image " + (dir / "cut.png").string(), "not an image OpenCV can read"},
      {"hands --video " + (dir / "text.avi").string() + models_flag(), "cannot read a video"},
      {"hands --image " + photo + " --out x.csv", "--out goes with --video"},
      {"hands --image " + photo + " --models " + (dir / "nowhere").string(), "no such folder"},
      {"hands --image " + dir.string(), "not a regular file"},
      // An output naming the input would replace it (a video became its own CSV).
      {"hands --image " + (dir / "text.jpg").string() + " --annotate " +
           (dir / "." / "text.jpg").string(),
       "is the input itself"},
      {"hands --video " + (dir / "text.avi").string() + " --out " + (dir / "text.avi").string(),
       "is the input itself"},
  };
  for (const auto& [args, message] : cases) {
    const auto r = run_mimi(args);
    EXPECT_EQ(r.status, 2) << args;
    EXPECT_EQ(count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(message), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
  EXPECT_EQ(mimi::testing::read_text(dir / "text.avi"), "not a video");
}

// A JPEG cut short still decodes (its lower part grey): the tracker runs, and the report and one
// warning say the file is damaged, in mimi's words rather than libjpeg's own line.
TEST(HandsCli, ACutJpegIsTrackedAndSaidToBeDamaged) {
  SKIP_WITHOUT_HAND_DATA();
  const auto dir = mimi::testing::scratch_dir("hands_cli_cut_jpeg");
  const std::string whole = mimi::testing::read_text(testing::palm_photo());
  std::ofstream(dir / "cut.jpg", std::ios::binary) << whole.substr(0, whole.size() * 2 / 3);
  const auto r =
      run_mimi("hands --image " + (dir / "cut.jpg").string() + models_flag() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const auto j = nlohmann::json::parse(r.out);
  ASSERT_TRUE(j["damaged"].is_string()) << r.out;
  EXPECT_NE(j["damaged"].get<std::string>().find("JPEG"), std::string::npos) << r.out;
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("damaged"), std::string::npos) << r.err;
  // The whole photo is not.
  const auto clean =
      run_mimi("hands --image " + testing::palm_photo().string() + models_flag() + " --json");
  ASSERT_EQ(clean.status, 0) << clean.err;
  EXPECT_TRUE(nlohmann::json::parse(clean.out)["damaged"].is_null());
  EXPECT_EQ(count_lines(clean.err), 0) << clean.err;
}

TEST(HandsCli, MissingModelsNameTheFileAndTheFix) {
  if (!std::filesystem::exists(testing::palm_photo()))
    GTEST_SKIP() << "no test photo " << testing::palm_photo();
  const auto empty = mimi::testing::scratch_dir("hands_cli_no_models");
  const auto r =
      run_mimi("hands --image " + testing::palm_photo().string() + " --models " + empty.string());
  EXPECT_EQ(r.status, 2);
  EXPECT_EQ(count_lines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find("palm_detection_lite.onnx"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(kModelsBuildCommand), std::string::npos) << r.err;
  // A damaged file: still one line, naming it.
  std::ofstream(empty / "palm_detection_lite.onnx") << "not a model";
  std::ofstream(empty / "hand_landmark_lite.onnx") << "not a model";
  const auto damaged =
      run_mimi("hands --image " + testing::palm_photo().string() + " --models " + empty.string());
  EXPECT_EQ(damaged.status, 2);
  EXPECT_EQ(count_lines(damaged.err), 1) << damaged.err;
  EXPECT_NE(damaged.err.find("damaged"), std::string::npos) << damaged.err;
  // The environment variable points there too.
  const auto env = run_mimi("hands --image " + testing::palm_photo().string(),
                            "MIMI_MODELS_DIR=" + empty.string() + " ");
  EXPECT_EQ(env.status, 2);
  EXPECT_NE(env.err.find(empty.string()), std::string::npos) << env.err;
}

}  // namespace
}  // namespace mimi::vision
