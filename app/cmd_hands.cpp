// mimi hands: the webcam hand tracker on a still image or a video file, headless.
#include <spdlog/spdlog.h>
#include <unistd.h>

#include <cctype>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <memory>
#include <opencv2/imgcodecs.hpp>

#include "app/cli_util.h"
#include "app/commands.h"
#include "engine/path_kind.h"
#include "vision/camera_capture.h"
#include "vision/command_features.h"
#include "vision/hand_skeleton.h"
#include "vision/hand_tracker.h"

namespace mimi {

namespace {
using Clock = std::chrono::steady_clock;

struct HandsOptions {
  std::string image, video, out, annotate, models;
  bool full = false;
  bool json = false;
  float min_span = 40.0f;
};

vision::HandTrackerOptions tracker_options(const HandsOptions& o, bool track) {
  vision::HandTrackerOptions t;
  if (!o.models.empty()) {
    if (!std::filesystem::is_directory(o.models))
      throw UsageError("--models " + o.models + ": no such folder");
    t.models_dir = o.models;
  }
  t.variant = o.full ? vision::ModelVariant::full : vision::ModelVariant::lite;
  t.track = track;
  return t;
}

nlohmann::json point_list(const vision::HandLandmarks& landmarks) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& p : landmarks) out.push_back({p.x(), p.y(), p.z()});
  return out;
}

void require_file(const std::string& flag, const std::string& path) {
  const PathKind kind = path_kind(path);
  if (kind == PathKind::nothing) throw UsageError(flag + " " + path + ": no such file");
  if (kind != PathKind::regular_file) throw UsageError(flag + " " + path + ": not a regular file");
}

// The image, and what its decoder said of it. libjpeg and libpng write their complaints on
// stderr themselves ("Premature end of JPEG file": a cut file, its lower part then grey); they
// are caught here, so that mimi says them once, in its own words. Runs before any other thread.
struct DecodedImage {
  cv::Mat image;
  std::string decoder_said;  // empty for a clean file
};

DecodedImage read_image(const std::string& flag, const std::string& path) {
  DecodedImage out;
  std::FILE* said = std::tmpfile();
  const int kept_stderr = said ? ::dup(STDERR_FILENO) : -1;
  if (kept_stderr >= 0) {
    std::fflush(stderr);
    ::dup2(::fileno(said), STDERR_FILENO);
  }
  std::string refused;
  try {
    out.image = cv::imread(path, cv::IMREAD_COLOR);
  } catch (const cv::Exception& e) {  // OpenCV's own limits
    refused = e.err.find("CV_IO_MAX_IMAGE_PIXELS") != std::string::npos
                  ? "it is larger than the 2^30 pixels OpenCV reads"
                  : "OpenCV refuses it: " + e.err;
  }
  if (kept_stderr >= 0) {
    std::fflush(stderr);
    ::dup2(kept_stderr, STDERR_FILENO);
    ::close(kept_stderr);
    std::rewind(said);
    char buf[512];
    while (std::fgets(buf, sizeof buf, said)) out.decoder_said += buf;
    while (!out.decoder_said.empty() &&
           std::isspace(static_cast<unsigned char>(out.decoder_said.back())))
      out.decoder_said.pop_back();
    for (char& c : out.decoder_said)
      if (c == '\n') c = ' ';
  }
  if (said) std::fclose(said);
  if (!refused.empty()) throw UsageError(flag + " " + path + ": " + refused);
  if (out.image.empty())
    throw UsageError(flag + " " + path + ": not an image OpenCV can read" +
                     (out.decoder_said.empty() ? "" : " (" + out.decoder_said + ")"));
  return out;
}

// An output that names the input would replace what is being read.
void require_other_than(const std::string& flag, const std::string& out, const std::string& in) {
  std::error_code ec;
  if (std::filesystem::equivalent(out, in, ec))
    throw UsageError(flag + " " + out + " is the input itself: it would be overwritten");
}

int run_image(const HandsOptions& o) {
  require_file("--image", o.image);
  if (!o.annotate.empty()) require_other_than("--annotate", o.annotate, o.image);
  const vision::HandTrackerOptions options =
      tracker_options(o, false);  // the flags before the file's content
  const DecodedImage decoded = read_image("--image", o.image);
  const cv::Mat& image = decoded.image;
  if (!decoded.decoder_said.empty())
    spdlog::warn("--image {}: the decoder says the file is damaged: {}", o.image,
                 decoded.decoder_said);
  vision::HandTracker tracker(options);
  const vision::HandObservation obs = tracker.process(image);
  nlohmann::json report = {
      {"hands", obs.hand ? 1 : 0},
      {"presence", obs.presence},
      {"palm_score", obs.palm_score},
      {"landmarks", nlohmann::json::array()},
      {"distances", nlohmann::json::array()},
      {"inference_ms", obs.inference_ms},
      {"damaged",
       decoded.decoder_said.empty() ? nlohmann::json() : nlohmann::json(decoded.decoder_said)}};
  if (obs.hand) {
    report["landmarks"] = point_list(obs.landmarks);
    report["distances"] = {obs.distances[0], obs.distances[1], obs.distances[2], obs.distances[3]};
  }
  if (!o.annotate.empty()) {
    cv::Mat drawn = image.clone();
    if (obs.hand) {
      vision::draw_hand_rect(drawn, obs.roi);
      vision::draw_hand_skeleton(drawn, obs.landmarks);
    }
    const std::string ext = std::filesystem::path(o.annotate).extension().string();
    std::vector<unsigned char> bytes;
    if (ext != ".png" && ext != ".jpg")
      throw UsageError("--annotate must name a .png or .jpg file");
    cv::imencode(ext, drawn, bytes);
    write_file_atomically(o.annotate, std::string(bytes.begin(), bytes.end()));
  }
  print_report(report, o.json);
  return 0;
}

std::string csv_header() {
  std::string h = "frame,time,hand,presence";
  for (const char* kind : {"dist", "norm"})
    for (int tip : {8, 12, 16, 20})
      h.append(",").append(kind).append("_4_").append(std::to_string(tip));
  for (int i = 0; i < vision::kHandLandmarks; ++i)
    for (const char* axis : {"x", "y", "z"}) h.append(",").append(axis).append(std::to_string(i));
  h.append("\n");
  return h;
}

// ",value", or just "," (an empty field) when there is no value.
void append_number(std::string& row, double value, bool present = true) {
  if (!present) {
    row += ',';
    return;
  }
  char buf[32];
  std::snprintf(buf, sizeof buf, ",%.6g", value);
  row += buf;
}

int run_video(const HandsOptions& o) {
  require_file("--video", o.video);
  if (!o.out.empty()) require_folder_of("--out", o.out);
  if (!o.out.empty()) require_other_than("--out", o.out, o.video);
  cv::VideoCapture capture;
  if (!vision::open_video_file(capture, o.video))
    throw UsageError("--video " + o.video + ": cannot read a video from it");
  double video_fps = capture.get(cv::CAP_PROP_FPS);
  if (!(video_fps > 0.0 && video_fps < 1000.0)) video_fps = 30.0;

  vision::HandTracker tracker(tracker_options(o, true));
  vision::FingerRangeNormaliser normaliser(o.min_span);
  Eigen::Vector4f command = Eigen::Vector4f::Zero();
  std::string csv = csv_header();
  long frames = 0, with_hand = 0, detections = 0;
  const auto start = Clock::now();
  for (cv::Mat frame; capture.read(frame) && !frame.empty(); ++frames) {
    const vision::HandObservation obs = tracker.process(frame);
    with_hand += obs.hand;
    detections += obs.detected;
    if (obs.hand) command = normaliser.update(obs.distances);
    if (o.out.empty()) continue;
    std::string row = std::to_string(frames);
    append_number(row, frames / video_fps);
    row += obs.hand ? ",1" : ",0";
    append_number(row, obs.presence);
    for (int i = 0; i < 4; ++i) append_number(row, obs.distances[i], obs.hand);
    for (int i = 0; i < 4; ++i) append_number(row, command[i]);  // held while the hand is lost
    for (const auto& p : obs.landmarks)
      for (int a = 0; a < 3; ++a) append_number(row, p[a], obs.hand);
    csv += row + "\n";
  }
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  if (frames == 0) throw UsageError("--video " + o.video + ": no frames could be read");
  if (!o.out.empty()) write_file_atomically(o.out, csv);
  spdlog::info("tracked {} frames of {} ({} with a hand, {} palm detections) in {:.2f} s", frames,
               o.video, with_hand, detections, seconds);
  print_report({{"frames", frames},
                {"frames_with_hand", with_hand},
                {"palm_detections", detections},
                {"fps", seconds > 0 ? frames / seconds : 0.0},
                {"video_fps", video_fps}},
               o.json);
  return 0;
}
}  // namespace

Subcommand add_hands_command(CLI::App& app) {
  auto opts = std::make_shared<HandsOptions>();
  CLI::App* sub = app.add_subcommand(
      "hands", "Track a hand (21 landmarks, thumb-to-fingertip distances) in an image or a video");
  sub->add_option("--image", opts->image, "A still image: print the hand found in it");
  sub->add_option("--video", opts->video, "A video file: track every frame");
  sub->add_option("--out", opts->out, "With --video: per-frame features CSV");
  sub->add_option("--annotate", opts->annotate,
                  "With --image: write it with the skeleton drawn (.png, .jpg)");
  sub->add_option("--models", opts->models,
                  "Folder of the ONNX hand models (default: models/hands)");
  sub->add_option("--min-span", opts->min_span,
                  "Narrowest range of a normalised distance, pixels (default 40)")
      ->check(finite_range(0.0, 10000.0));
  sub->add_flag("--full", opts->full, "The full models instead of the lite ones");
  sub->add_flag("--json", opts->json, "Print one JSON object on stdout");
  return {sub, [opts] {
            if (opts->image.empty() == opts->video.empty())
              throw UsageError("give exactly one of --image FILE or --video FILE");
            if (!opts->image.empty() && !opts->out.empty())
              throw UsageError("--out goes with --video (an image's report is printed)");
            if (!opts->video.empty() && !opts->annotate.empty())
              throw UsageError("--annotate goes with --image");
            return opts->image.empty() ? run_video(*opts) : run_image(*opts);
          }};
}

}  // namespace mimi
