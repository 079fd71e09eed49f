#include "app/video_export.h"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <optional>

#include "app/camera_frames.h"
#include "app/cli_util.h"
#include "app/partial_file.h"
#include "app/scene_raster.h"

namespace mimi {

std::string vector_text(const Eigen::VectorXd& v) {
  std::string out = "(";
  for (int i = 0; i < v.size(); ++i) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "%s%.2f", i ? ", " : "", v[i]);
    out += buf;
  }
  return out + ")";
}

std::string replay_caption(const ReplayItem& item, int frame, int frames) {
  const BlockRecord& b = item.block;
  std::string block = b.phase;
  if (b.phase != "practice") block.append(" ").append(std::to_string(b.phase_index + 1));
  char mi[48] = "not scored";
  if (b.mi) std::snprintf(mi, sizeof mi, "MI %.3f", *b.mi);
  char text[256];
  std::snprintf(text, sizeof text, "episode %d  |  block %s  |  %s  |  step %d / %d", item.number,
                block.c_str(), mi, frame, frames - 1);
  return text;
}

std::string params_caption(const BlockRecord& block) {
  return "params " + vector_text(block.params);
}

namespace {
// Text broken at spaces into lines of at most `per_line` characters (at most `max_lines` of
// them), the first at `at`, each `step` pixels under the last.
void put_lines(cv::Mat& frame, const std::string& text, cv::Point at, std::size_t per_line,
               int max_lines, int step, double scale, cv::Scalar color) {
  std::size_t from = 0;
  for (int line = 0; from < text.size() && line < max_lines; ++line) {
    std::size_t n = std::min(per_line, text.size() - from);
    const std::size_t space = text.rfind(' ', from + n);
    if (from + n < text.size() && space != std::string::npos && space > from) n = space - from + 1;
    cv::putText(frame, text.substr(from, n), {at.x, at.y + step * line}, cv::FONT_HERSHEY_SIMPLEX,
                scale, color, 1, cv::LINE_AA);
    from += n;
  }
}

// The camera frame a step's reading names, fitted into the top of `area` with its caption under
// it, or why there is none (kept in problems, once each); true when a frame was drawn.
bool draw_camera_frame(CameraFrames& camera, const nlohmann::json& reading, cv::Mat& frame,
                       cv::Rect area, std::vector<std::string>& problems) {
  cv::Mat image;
  if (!camera.read(reading, image)) {
    put_lines(frame, camera.why(), {area.x + 8, area.y + 20}, std::max(10, (area.width - 16) / 7),
              6, 18, 0.4, {40, 180, 240});
    if (std::find(problems.begin(), problems.end(), camera.why()) == problems.end())
      problems.push_back(camera.why());
    return false;
  }
  const int w = area.width - 8;
  const int h = std::min(area.height - 30, w * image.rows / image.cols);
  cv::resize(image, frame(cv::Rect(area.x + 4, area.y, w, h)), {w, h}, 0, 0, cv::INTER_AREA);
  cv::putText(frame, camera.caption(), {area.x + 8, area.y + h + 20}, cv::FONT_HERSHEY_SIMPLEX,
              0.45, {200, 200, 205}, 1, cv::LINE_AA);
  return true;
}

// The captions' size: as set at 640x480 and above, smaller in a smaller video so that they keep
// to the frame and leave the scene in view.
double caption_scale(cv::Size frame) {
  return std::min({1.0, frame.width / 640.0, frame.height / 480.0});
}

// A second of frames in a damaged episode's place, saying why it cannot be shown (a bad row's
// reason is one line; it is broken at spaces into lines that fit the width).
void write_damaged_card(cv::VideoWriter& writer, VideoReport& report, const ReplayItem& item,
                        const std::string& why, cv::Size size) {
  cv::Mat frame(size, CV_8UC3, cv::Scalar(24, 20, 20));
  const double text = caption_scale(size);
  const auto px = [&](int at_full_size) {
    return static_cast<int>(std::lround(at_full_size * text));
  };
  cv::putText(frame,
              "episode " + std::to_string(item.number) + " cannot be shown:", {px(10), px(40)},
              cv::FONT_HERSHEY_SIMPLEX, 0.6 * text, {40, 180, 240}, 1, cv::LINE_AA);
  put_lines(frame, why, {px(10), px(70)}, std::max(20, (size.width - px(20)) / std::max(1, px(9))),
            8, px(24), 0.5 * text, {235, 235, 235});
  const int frames = std::max(1, static_cast<int>(report.fps + 0.5));
  for (int i = 0; i < frames; ++i) writer.write(frame);
  report.frames += frames;
  report.damaged.push_back({item.number, why});
}

// OpenCV hands FFmpeg the rate as n / 10^k, with the fewest decimals k that give it to 0.001,
// and MPEG-4 takes no n above 65535: 1000/9 fps (111111/1000) could not be written. Fewer
// decimals then, which puts the video's clock off by less than 0.01 %.
double mpeg4_frame_rate(double fps) {
  for (double scale = 1000; scale > 1; scale /= 10)
    if (std::round(fps * scale) <= 65535) return std::round(fps * scale) / scale;
  return std::round(fps);
}

}  // namespace

VideoReport export_replay_video(const std::string& recording, const ReplayIndex& index,
                                const std::vector<int>& numbers, const std::string& out, int width,
                                int height, bool replace) {
  const std::filesystem::path target(out);
  if (target.extension() != ".mp4")
    throw UsageError("--export-video " + out + ": the file must end in .mp4");
  if (width % 2 || height % 2)
    throw UsageError("--export-video: MPEG-4 takes only even sizes, not " + std::to_string(width) +
                     "x" + std::to_string(height));
  VideoReport report;
  report.fps = mpeg4_frame_rate(1000.0 / index.step_period_ms);
  require_folder_of("--export-video", out);
  require_file_or_nothing_at("--export-video", out);
  if (!replace && std::filesystem::exists(target))
    throw UsageError("--export-video " + out + " exists; pass --force to replace it");
  PartialFile partial(out);
  const double text = caption_scale({width, height});
  const auto px = [&](int at_full_size) {
    return static_cast<int>(std::lround(at_full_size * text));
  };
  const int header = px(80);  // three caption lines above the scene, inside the height asked for
  const int scene_h = height - header;
  // FFmpeg's MPEG-4 writer, asked for by name: OpenCV would otherwise try GStreamer first.
  cv::VideoWriter writer(partial.path(), cv::CAP_FFMPEG,
                         cv::VideoWriter::fourcc('m', 'p', '4', 'v'), report.fps,
                         cv::Size(width, height));
  if (!writer.isOpened())
    throw UsageError("--export-video " + out + ": cannot write a video there");
  Recorder recorder = Recorder::open_to_read(recording);
  // A webcam session's kept camera frames go right of the task, on 40 % of the width.
  std::optional<CameraFrames> camera;
  const nlohmann::json& source = index.session.source;
  if (source.is_object() && source.value("device", "") == "webcam") camera.emplace(recording);
  const int camera_w = camera ? width * 2 / 5 : 0, scene_w = width - camera_w;
  for (int n : numbers) {
    const ReplayItem& item = index.items[n - 1];
    EpisodeRecord episode;
    ReplayFrames frames;
    std::string why;
    try {
      episode = recorder.episode(item.episode.id, true);
      frames = replay_episode(index.session.task, episode);
    } catch (const std::invalid_argument& e) {
      why = e.what();
    } catch (const std::runtime_error& e) {  // SQLite's: the file damaged since it was indexed
      why = e.what();
    }
    if (!why.empty()) {  // a damaged episode is said in its place; the others are still exported
      write_damaged_card(writer, report, item, why, {width, height});
      continue;
    }
    const int count = static_cast<int>(frames.scenes.size());
    if (frames.diverged_at >= 0) report.departed.push_back({item.number, frames.diverged_at});
    const std::string departed = "the re-simulation departs from the recorded states at step " +
                                 std::to_string(frames.diverged_at);
    for (int t = 0; t < count; ++t) {
      cv::Mat frame(height, width, CV_8UC3, cv::Scalar(24, 20, 20));
      rasterize_scene(frames.scenes[t], scene_w, scene_h)
          .copyTo(frame(cv::Rect(0, header, scene_w, scene_h)));
      // The final state's frame shows the last step's camera frame.
      if (camera && !episode.steps.empty()) {
        const StepRecord& step = episode.steps[std::min<std::size_t>(t, episode.steps.size() - 1)];
        report.camera_frames +=
            draw_camera_frame(*camera, step.device, frame,
                              cv::Rect(scene_w, header, camera_w, scene_h), report.camera_problems);
      }
      const auto caption = [&](const std::string& line, int y, cv::Scalar color) {
        cv::putText(frame, line, {px(10), y}, cv::FONT_HERSHEY_SIMPLEX, 0.5 * text, color, 1,
                    cv::LINE_AA);
      };
      caption(replay_caption(item, t, count), px(22), {235, 235, 235});
      caption(params_caption(item.block), px(46), {235, 235, 235});
      caption("command " + vector_text(frames.commands[t]) + "   action " +
                  vector_text(frames.actions[t]),
              px(70), {40, 180, 240});
      if (frames.diverged_at >= 0 && t >= frames.diverged_at)
        caption(departed, header + px(22), {40, 180, 240});
      writer.write(frame);
      ++report.frames;
    }
    ++report.episodes;
  }
  writer.release();
  partial.rename_to_target();
  return report;
}

}  // namespace mimi
