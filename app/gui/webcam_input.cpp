#include "app/gui/webcam_input.h"

#include <imgui.h>
#include <spdlog/spdlog.h>

#include <cmath>
#include <filesystem>
#include <opencv2/imgproc.hpp>
#include <stdexcept>

#include "engine/path_kind.h"

namespace mimi {

namespace {
// Two decimals of a pixel are finer than the tracker's precision and keep the rows short.
double rounded(float v) {
  return std::round(static_cast<double>(v) * 100.0) / 100.0;
}

// What the recording keeps of a tracked frame with each step.
nlohmann::json step_reading(const vision::HandSnapshot& s) {
  nlohmann::json landmarks = nlohmann::json::array(), distances = nlohmann::json::array();
  if (s.hand) {
    for (const Eigen::Vector3f& p : s.landmarks)
      for (int k = 0; k < 3; ++k) landmarks.push_back(rounded(p[k]));
    for (int k = 0; k < 4; ++k) distances.push_back(rounded(s.distances[k]));
  }
  nlohmann::json reading = {{"frame", s.frame_index},
                            {"hand", s.hand},
                            {"presence", rounded(s.presence)},
                            {"landmarks", landmarks},
                            {"distances", distances}};
  if (s.video_frame >= 0) {
    reading["video_file"] = s.video_file;
    reading["video_frame"] = s.video_frame;
  }
  return reading;
}

bool is_index(const std::string& s) {
  return !s.empty() && s.size() < 4 && s.find_first_not_of("0123456789") == std::string::npos;
}
}  // namespace

nlohmann::json WebcamSettings::to_json() const {
  return {{"camera", camera},
          {"width", width},
          {"height", height},
          {"models", full_models ? "full" : "lite"},
          {"save_video", save_video}};
}

WebcamSettings WebcamSettings::from_json(const nlohmann::json& source) {
  WebcamSettings s;
  s.camera = source.value("camera", s.camera);
  s.width = source.value("width", s.width);
  s.height = source.value("height", s.height);
  s.full_models = source.value("models", std::string("lite")) == "full";
  s.save_video = source.value("save_video", false);
  return s;
}

vision::CaptureSource capture_source(const WebcamSettings& settings) {
  if (settings.width < 64 || settings.height < 64 || settings.width > 4096 ||
      settings.height > 4096)
    throw std::invalid_argument("camera resolution " + std::to_string(settings.width) + "x" +
                                std::to_string(settings.height) + " is out of range");
  vision::CaptureSource source;
  if (is_index(settings.camera)) {
    // Asked before a session is recorded: once it runs, a camera that fails only pauses it.
    const int index = std::stoi(settings.camera);
    const std::string device = "/dev/video" + std::to_string(index);
    if (!std::filesystem::exists(device))
      throw std::invalid_argument("camera " + settings.camera + ": there is no " + device +
                                  " (is the camera plugged in?)");
    source = vision::CaptureSource::camera(index);
  } else {
    if (path_kind(settings.camera) != PathKind::regular_file)
      throw std::invalid_argument("camera '" + settings.camera +
                                  "' is neither a camera index nor a video file");
    if (!vision::video_file_has_a_frame(settings.camera))
      throw std::invalid_argument("camera '" + settings.camera +
                                  "': not a video OpenCV can read a frame from");
    source = vision::CaptureSource::video_file(settings.camera, true);
  }
  source.width = settings.width;
  source.height = settings.height;
  return source;
}

WebcamInput::WebcamInput(const WebcamSettings& settings, LatestCommandSource& feed,
                         const std::string& recording)
    : settings_(settings), feed_(feed), recording_(recording) {
  start_tracking();
}

WebcamInput::~WebcamInput() {
  feed_.set_before_commit(nullptr);
  if (tracking_) tracking_->stop();
}

void WebcamInput::start_tracking() {
  feed_.set_before_commit(nullptr);  // the runner may be syncing the old thread's video
  if (tracking_) tracking_->stop();
  vision::HandTrackingOptions options;
  options.source = capture_source(settings_);
  options.tracker.variant =
      settings_.full_models ? vision::ModelVariant::full : vision::ModelVariant::lite;
  if (settings_.save_video) {
    options.save_video_beside = recording_;
    spdlog::info("camera frames go to {}",
                 vision::next_camera_video_path(recording_).filename().string());
  }
  tracking_ = std::make_unique<vision::HandTrackingThread>(options);  // loads the models, or throws
  const nlohmann::json stored = feed_.save_state();
  if (stored.is_object() && stored.contains("normaliser")) {
    tracking_->load_normaliser(stored["normaliser"]);  // a resumed session keeps its calibration
    calibrated_ = true;
  }
  tracking_->set_snapshot_callback([this](const vision::HandSnapshot& s) {
    feed_.set(s.command.cast<double>(), step_reading(s));
  });
  tracking_->start();
  if (settings_.save_video) {
    vision::HandTrackingThread* tracking = tracking_.get();
    feed_.set_before_commit([tracking] {
      if (!tracking->sync_video())
        spdlog::warn("the camera video could not be synced to disk: a power cut may lose frames");
    });
  }
  last_status_ = vision::TrackingStatus::starting;
}

void WebcamInput::poll(StudySession& session) {
  snapshot_ = tracking_->snapshot();
  const vision::TrackingStatus status = snapshot_.status;
  using vision::TrackingStatus;
  // A restarted camera lets the session go on at its first frame, whose command the feed then
  // holds (the tracker feeds it before it publishes): before it, steps took the last command
  // of the camera that had failed.
  if (resume_at_first_frame_ && (status == TrackingStatus::ok || status == TrackingStatus::lost)) {
    resume_at_first_frame_ = false;
    if (session.paused() && session.paused_by() == PausedBy::kCamera)
      session.set_paused(false, PausedBy::kCamera);
  }
  if (status == last_status_) return;
  const nlohmann::json detail = {{"frame", snapshot_.frame_index}, {"message", snapshot_.message}};
  if (status == TrackingStatus::lost) session.post_event("hand_lost", detail.dump());
  if (status == TrackingStatus::ok && last_status_ == TrackingStatus::lost)
    session.post_event("hand_found", detail.dump());
  if (camera_failed()) {
    spdlog::error("camera: {}", snapshot_.message);
    session.post_event("camera_failed", detail.dump());
    if (!session.paused()) session.set_paused(true, PausedBy::kCamera);
  }
  last_status_ = status;
}

bool WebcamInput::camera_failed() const {
  return snapshot_.status == vision::TrackingStatus::camera_failed ||
         snapshot_.status == vision::TrackingStatus::ended;
}

void WebcamInput::restart(StudySession& session) {
  try {
    start_tracking();
    snapshot_ = tracking_->snapshot();  // the new camera's: starting
    session.post_event("camera_restarted", nlohmann::json({{"camera", settings_.camera}}).dump());
    resume_at_first_frame_ = session.paused() && session.paused_by() == PausedBy::kCamera;
  } catch (const std::exception& e) {
    snapshot_.message = e.what();
    session.post_event("camera_failed", nlohmann::json({{"message", e.what()}}).dump());
  }
}

void WebcamInput::begin_calibration() {
  tracking_->begin_calibration();
  calibrating_ = true;
}

bool WebcamInput::end_calibration(StudySession& session) {
  if (!tracking_->end_calibration()) return false;
  calibrating_ = false;
  calibrated_ = true;
  const nlohmann::json normaliser = tracking_->save_normaliser();
  feed_.set_device_state({{"normaliser", normaliser}});
  session.post_event("calibration", normaliser.dump());
  spdlog::info("calibration ended");
  return true;
}

ImTextureID WebcamInput::preview_texture() {
  const cv::Mat& bgr = snapshot_.preview;
  if (!bgr.empty() && (snapshot_.sequence != texture_sequence_ || !texture_.id())) {
    texture_.upload(bgr);
    texture_sequence_ = snapshot_.sequence;
  }
  return texture_.id();
}

float WebcamInput::preview_aspect() const {
  const cv::Mat& p = snapshot_.preview;
  return p.empty() ? 4.0f / 3.0f : static_cast<float>(p.cols) / static_cast<float>(p.rows);
}

void draw_camera_panel(WebcamInput& webcam, StudySession& session) {
  ImGui::SetNextWindowPos(ImVec2(20, 20), ImGuiCond_Appearing);
  ImGui::SetNextWindowBgAlpha(0.96f);
  if (ImGui::Begin("Camera (F2)", nullptr, ImGuiWindowFlags_AlwaysAutoResize))
    draw_camera_status(webcam, session, std::min(360.0f, ImGui::GetIO().DisplaySize.x / 3));
  ImGui::End();
}

void draw_camera_status(WebcamInput& webcam, StudySession& session, float width) {
  const vision::HandSnapshot& s = webcam.snapshot();
  if (const ImTextureID tex = webcam.preview_texture())
    ImGui::Image(tex, ImVec2(width, width / webcam.preview_aspect()));
  else
    ImGui::Dummy(ImVec2(width, width * 0.75f));
  const ImVec4 colour = s.status == vision::TrackingStatus::ok ? ImVec4(0.45f, 0.85f, 0.45f, 1)
                                                               : ImVec4(0.95f, 0.6f, 0.3f, 1);
  ImGui::TextColored(colour, "Tracking: %s", vision::to_string(s.status));
  if (!s.message.empty()) ImGui::TextWrapped("%s", s.message.c_str());
  ImGui::Text("%.1f FPS, latency %.0f ms (mean %.0f), inference %.0f ms", s.fps, s.latency_ms,
              s.mean_latency_ms, s.inference_ms);
  ImGui::Text("frames %lld, with hand %lld, palm detections %lld, dropped %lld",
              static_cast<long long>(s.frames_tracked), static_cast<long long>(s.frames_with_hand),
              static_cast<long long>(s.palm_detections), static_cast<long long>(s.frames_dropped));
  ImGui::Text("command %+.2f %+.2f %+.2f %+.2f", s.command[0], s.command[1], s.command[2],
              s.command[3]);
  ImGui::Text("calibration: %s", webcam.calibrating()  ? "running"
                                 : webcam.calibrated() ? "done"
                                                       : "running min/max");
  if (webcam.camera_failed() && ImGui::Button("Restart camera")) webcam.restart(session);
}

void draw_participant_preview(WebcamInput& webcam, const ImFont* font) {
  const ImTextureID tex = webcam.preview_texture();
  if (!tex) return;
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  const float w = std::max(120.0f, display.x / 8), h = w / webcam.preview_aspect();
  const ImVec2 max(display.x - 16, display.y - 16), min(max.x - w, max.y - h);
  ImDrawList* list = ImGui::GetForegroundDrawList();
  list->AddImage(tex, min, max);
  const vision::HandSnapshot& s = webcam.snapshot();
  if (s.hand) return;
  const char* text = webcam.camera_failed() ? "Camera stopped" : "Hand not visible";
  list->AddRect(min, max, IM_COL32(240, 150, 60, 255), 0, 0, 3);
  list->AddText(font, font->FontSize, ImVec2(min.x, min.y - font->FontSize - 6),
                IM_COL32(240, 150, 60, 255), text);
}

}  // namespace mimi
