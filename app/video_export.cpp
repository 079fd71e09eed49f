#include "app/video_export.h"

#include <cstdio>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>

#include "app/cli_util.h"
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
  char text[512];
  std::snprintf(text, sizeof text, "episode %d  |  block %s  |  params %s  |  %s  |  step %d / %d",
                item.number, block.c_str(), vector_text(b.params).c_str(), mi, frame, frames - 1);
  return text;
}

VideoReport export_replay_video(const std::string& recording, const ReplayIndex& index,
                                const std::vector<int>& numbers, const std::string& out, int width,
                                int height) {
  const std::filesystem::path target(out);
  if (target.extension() != ".mp4")
    throw UsageError("--export-video " + out + ": the file must end in .mp4");
  const std::string partial =
      (target.parent_path() / (target.stem().string() + ".partial.mp4")).string();
  VideoReport report;
  report.fps = 1000.0 / index.step_period_ms;
  const int header = 56;
  require_folder_of("--export-video", out);
  // FFmpeg's MPEG-4 writer, asked for by name: OpenCV would otherwise try GStreamer first.
  cv::VideoWriter writer(partial, cv::CAP_FFMPEG, cv::VideoWriter::fourcc('m', 'p', '4', 'v'),
                         report.fps, cv::Size(width, height + header));
  if (!writer.isOpened())
    throw UsageError("--export-video " + out + ": cannot write a video there");
  Recorder recorder = Recorder::open(recording);
  for (int n : numbers) {
    const ReplayItem& item = index.items[n - 1];
    EpisodeRecord episode;
    for (EpisodeRecord& e : recorder.episodes(item.block.id, true))
      if (e.index == item.episode.index) episode = std::move(e);
    const ReplayFrames frames = replay_episode(index.session.task, episode);
    const int count = static_cast<int>(frames.scenes.size());
    for (int t = 0; t < count; ++t) {
      cv::Mat frame(height + header, width, CV_8UC3, cv::Scalar(24, 20, 20));
      rasterize_scene(frames.scenes[t], width, height)
          .copyTo(frame(cv::Rect(0, header, width, height)));
      cv::putText(frame, replay_caption(item, t, count), {10, 22}, cv::FONT_HERSHEY_SIMPLEX, 0.5,
                  {235, 235, 235}, 1, cv::LINE_AA);
      cv::putText(frame,
                  "command " + vector_text(frames.commands[t]) + "   action " +
                      vector_text(frames.actions[t]),
                  {10, 46}, cv::FONT_HERSHEY_SIMPLEX, 0.5, {40, 180, 240}, 1, cv::LINE_AA);
      writer.write(frame);
      ++report.frames;
    }
    ++report.episodes;
  }
  writer.release();
  std::filesystem::rename(partial, target);
  return report;
}

}  // namespace mimi
