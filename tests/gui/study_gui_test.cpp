// The desktop app end to end, under a private Xvfb: a session driven by a simulated participant,
// a screenshot of every screen checked for what it must show, and the real X pointer steering
// the cursor through a rotated interface.
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <functional>
#include <nlohmann/json.hpp>
#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <opencv2/videoio.hpp>
#include <thread>

#include "app/gui/setup_screen.h"
#include "engine/recorder.h"
#include "engine/session_notes.h"
#include "support/csv_table.h"
#include "support/loopback_udp.h"
#include "support/recording_damage.h"
#include "support/run_mimi.h"
#include "support/small_disk.h"
#include "support/virtual_display.h"
#include "support/window_close.h"
#include "vision/vision_test_data.h"

namespace mimi {
namespace {

using testing::LoopbackUdpSocket;
using testing::run_mimi;
using testing::scratch_dir;
using testing::VirtualDisplay;

#define REQUIRE_DISPLAY(display) \
  if (!(display).ok()) GTEST_SKIP() << "no virtual display: " << (display).problem()
#define REQUIRE_XDOTOOL()                                     \
  if (std::system("command -v xdotool >/dev/null 2>&1") != 0) \
  GTEST_SKIP() << "xdotool is not installed"

// A short cursor protocol: 2 practice episodes, phases of 2 and 3 blocks of 3 episodes, quick
// steps. extra (", \"key\": value, ...") adds keys or replaces these (a config may not write
// one twice).
std::string write_short_config(const std::filesystem::path& dir, const std::string& extra = "") {
  const auto path = dir / "short.json";
  nlohmann::json config = nlohmann::json::parse(
      R"({"task": "cursor", "practice_episodes": 2, "episodes_per_block": 3,
    "phase_a_interfaces": 2, "phase_b_interfaces": 3, "n_initial": 2, "estimator_steps": 200,
    "estimator_seeds": 1, "step_period_ms": 5, "between_block_seconds": 0.5})");
  if (!extra.empty()) config.update(nlohmann::json::parse("{" + extra.substr(1) + "}"));
  std::ofstream(path) << config.dump();
  return path.string();
}

// The short protocol with one practice episode through a quarter turn (right moves up), at 4 ms
// steps.
std::string write_quarter_turn_practice_config(const std::filesystem::path& dir) {
  return write_short_config(dir,
                            R"(, "practice_episodes": 1, "practice_params": [1.5707963267948966],
    "step_period_ms": 4)");
}

// `mimi study ARGS` in the background on the display, for tests that act on its window as a
// person would (xdotool); close() sends SIGTERM, as closing the window does.
class BackgroundStudy {
 public:
  BackgroundStudy(const VirtualDisplay& display, const std::filesystem::path& dir,
                  const std::string& args, const std::string& subcommand = "study")
      : env_(display.env()), dir_(dir) {
    const std::string cmd = env_ + MIMI_BINARY + " " + subcommand + " " + args + " >" +
                            (dir / "out.txt").string() + " 2>&1 & echo $! > " +
                            (dir / "pid").string();
    if (std::system(cmd.c_str()) == 0) pid_ = std::stoi(testing::read_text(dir / "pid"));
  }
  ~BackgroundStudy() { close(); }

  // Waits for the window and runs the xdotool command on it (%1): the window may be found
  // before it is mapped, when acting on it fails, so it tries again.
  bool wait_for_window(const std::string& command) {
    for (int i = 0; i < 50 && pid_ > 0; ++i) {
      if (xdotool("search --sync --name '^MIMI Studio$' " + command, 20) == 0) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(200));
    }
    return false;
  }
  int xdotool(const std::string& command, int timeout_s = 5) const {
    return std::system((env_ + "timeout " + std::to_string(timeout_s) + " xdotool " + command +
                        " >>" + (dir_ / "xdotool.txt").string() + " 2>&1")
                           .c_str());
  }
  // Waits for the participant's window, then for the dashboard's own, which opens after it (a
  // while later under ASan), and for the dashboard's first frames.
  bool wait_for_dashboard_window() {
    if (!wait_for_window("mousemove --window %1 100 100")) return false;
    if (xdotool("search --sync --name 'experimenter dashboard'", 20) != 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    return true;
  }
  // A click of the real pointer at (x, y) in the window whose name matches window (a regex).
  int click(const std::string& window, int x, int y) const {
    return xdotool("search --name '" + window + "' mousemove --window %1 " + std::to_string(x) +
                   " " + std::to_string(y) + " click 1");
  }
  bool running() const { return pid_ > 0 && ::kill(pid_, 0) == 0; }
  // True once the app has ended by itself, within `seconds`.
  bool exits(int seconds = 10) const {
    for (int i = 0; i < seconds * 10; ++i) {
      if (!running()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }
  // True when the app exited within 15 s of SIGTERM (else it is killed).
  bool close() {
    if (pid_ <= 0) return true;
    ::kill(pid_, SIGTERM);
    bool exited = false;
    for (int i = 0; i < 300 && !exited; ++i) {
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
      exited = ::kill(pid_, 0) != 0;
    }
    if (!exited) ::kill(pid_, SIGKILL);
    pid_ = -1;
    return exited;
  }
  // Ends the app as a power cut or a crash would, with no chance to finish anything.
  void kill() {
    if (pid_ <= 0) return;
    ::kill(pid_, SIGKILL);
    for (int i = 0; i < 100 && running(); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    pid_ = -1;
  }
  // What an xdotool command prints (its stdout), empty if it failed.
  std::string xdotool_output(const std::string& command) const {
    const auto out = dir_ / "xdotool_out.txt";
    const std::string cmd = env_ + "timeout 5 xdotool " + command + " >" + out.string() + " 2>>" +
                            (dir_ / "xdotool.txt").string();
    return std::system(cmd.c_str()) == 0 ? testing::read_text(out) : "";
  }
  std::string output() const {
    return testing::read_text(dir_ / "out.txt") + testing::read_text(dir_ / "xdotool.txt");
  }
  // True once the app's output holds line `times` times, within `seconds`.
  bool logs(const std::string& line, int seconds = 10, int times = 1) const {
    for (int i = 0; i < seconds * 10; ++i) {
      const std::string out = output();
      int seen = 0;
      for (auto at = out.find(line); at != std::string::npos; at = out.find(line, at + 1)) ++seen;
      if (seen >= times) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    }
    return false;
  }

 private:
  std::string env_;
  std::filesystem::path dir_;
  pid_t pid_ = -1;
};

// The webcam's calibration runs for `calibration`, then ends (Enter, again until the app says it
// ended: it goes on while no hand has been seen, which takes a while on a loaded machine) and
// the practice starts (space); false if a key could not be sent or it did not end in 20 s.
bool calibrate_and_start(const BackgroundStudy& app, std::chrono::milliseconds calibration) {
  std::this_thread::sleep_for(calibration);
  bool ended = false;
  for (int i = 0; i < 50 && !ended; ++i) {
    if (app.xdotool("key Return") != 0) return false;
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    ended = app.output().find("calibration ended") != std::string::npos;
  }
  return ended && app.xdotool("key space") == 0;
}

// The recording in data for which ready(recording) holds, looking `tries` times 0.1 s apart (10 s
// by default); empty if none.
std::string wait_for_recording(const std::filesystem::path& data,
                               const std::function<bool(const Recorder&)>& ready, int tries = 100) {
  for (int i = 0; i < tries; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    std::error_code ec;
    for (const auto& f : std::filesystem::directory_iterator(data, ec))
      if (f.path().extension() == ".sqlite") {
        try {
          if (ready(Recorder::open(f.path().string()))) return f.path().string();
        } catch (const std::exception&) {
        }
      }
  }
  return "";
}

// The recording in data that has `episodes` committed episodes; empty if none within 10 s.
std::string wait_for_committed_episode(const std::filesystem::path& data, int episodes = 1) {
  return wait_for_recording(data, [&](const Recorder& r) { return r.episode_count() >= episodes; });
}

// Pixels of img within tolerance of an RGB colour.
int count_color(const cv::Mat& bgr, int r, int g, int b, int tolerance = 12) {
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += std::abs(p[2] - r) <= tolerance && std::abs(p[1] - g) <= tolerance &&
           std::abs(p[0] - b) <= tolerance;
    }
  return n;
}
int count_bright(const cv::Mat& bgr) {  // near-white text and shapes
  int n = 0;
  for (int y = 0; y < bgr.rows; ++y)
    for (int x = 0; x < bgr.cols; ++x) {
      const cv::Vec3b p = bgr.at<cv::Vec3b>(y, x);
      n += p[0] > 225 && p[1] > 225 && p[2] > 225;
    }
  return n;
}

cv::Mat screenshot(const VirtualDisplay& display, const std::string& args,
                   const std::filesystem::path& png) {
  auto r = run_mimi(args + " --screenshot " + png.string(), display.env());
  if (r.status !=
      0) {  // seen once on a machine loaded far past its cores: say so, and try once more
    std::fprintf(stderr, "screenshot %s: first attempt exited %d: %s\n", png.c_str(), r.status,
                 r.err.c_str());
    r = run_mimi(args + " --screenshot " + png.string(), display.env());
  }
  EXPECT_EQ(r.status, 0) << r.err;
  cv::Mat img = cv::imread(png.string());
  EXPECT_FALSE(img.empty()) << png;
  return img;
}

TEST(StudyGui, SimulatedParticipantRunsTheWholeFlowIntoAValidRecording) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_full");
  const std::string config = write_short_config(dir);
  const auto r = run_mimi("study --drive sim --config " + config + " --data-dir " +
                              (dir / "data").string() + " --participant 3 --exit-when-done --json",
                          display.env());
  ASSERT_EQ(r.status, 0) << r.err;
  const auto report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["status"], "finished");
  EXPECT_EQ(report["episodes"], 2 + 2 * 3 + 3 * 3);
  // The loop kept drawing while the blocks were scored. Its 60 FPS target is measured from the
  // report's frames in Release; here, where the sanitizers slow every frame, only a floor.
  EXPECT_GT(report["frames"]["fps"].get<double>(), 5.0);

  const Recorder rec = Recorder::open(report["recording"].get<std::string>());
  EXPECT_EQ(rec.session().phase_order, "BA");  // participant 3 is odd
  EXPECT_EQ(rec.session().participant, 3);
  const auto blocks = rec.blocks();
  ASSERT_EQ(blocks.size(), 1u + 3 + 2);
  for (const BlockRecord& b : blocks) {
    EXPECT_EQ(b.mi.has_value(), b.phase != "practice") << b.id;
    for (const EpisodeRecord& e : rec.episodes(b.id, true))
      EXPECT_EQ(static_cast<int>(e.steps.size()), e.length);
  }
  EXPECT_EQ(rec.questionnaires().size(), 2u);
  int frame_events = 0;
  for (const auto& [kind, detail] : rec.events())
    if (kind == "frame_times") {
      ++frame_events;
      EXPECT_GT(nlohmann::json::parse(detail)["frames"].get<int>(), 0);
    }
  EXPECT_GE(frame_events, 2);
}

TEST(StudyGui, EveryScreenShowsWhatItMust) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_screens");
  // As short as still shows every screen: one block per phase.
  const std::string config =
      write_short_config(dir, R"(, "practice_episodes": 1, "episodes_per_block": 2,
    "phase_a_interfaces": 1, "phase_b_interfaces": 1, "n_initial": 1, "estimator_steps": 100)");
  const std::string sim =
      "study --drive sim --config " + config + " --data-dir " + (dir / "data").string();

  // Setup: the experimenter's form and its Start button (ImGui's button colour), no task.
  const cv::Mat setup =
      screenshot(display, "study --data-dir " + (dir / "setup").string() + " --after-frames 3",
                 dir / "setup.png");
  ASSERT_FALSE(setup.empty());
  EXPECT_EQ(setup.cols, 1280);
  EXPECT_EQ(setup.rows, 800);
  EXPECT_GT(count_bright(setup), 2000);
  EXPECT_GT(count_color(setup, 41, 74, 122, 10), 5000);  // buttons and fields
  EXPECT_GT(count_color(setup, 40, 200, 90),
            100);  // the green "Ready" line: the defaults are valid

  const cv::Mat instructions =
      screenshot(display, sim + " --screenshot-screen instructions --after-frames 3",
                 dir / "instructions.png");
  EXPECT_GT(count_color(instructions, 40, 110, 200), 10000);  // the big Start button
  EXPECT_GT(count_bright(instructions), 5000);                // the large instruction text

  const cv::Mat task =
      screenshot(display, sim + " --screenshot-screen task --after-frames 3", dir / "task.png");
  EXPECT_GT(count_color(task, 40, 200, 90), 1500);  // the target
  EXPECT_GT(count_bright(task), 300);               // the cursor and the status line

  const cv::Mat between = screenshot(
      display, sim + " --screenshot-screen between_blocks --after-frames 2", dir / "between.png");
  EXPECT_GT(count_bright(between), 3000);           // "Block 1 of 1 done"
  EXPECT_EQ(count_color(between, 40, 200, 90), 0);  // no task

  const cv::Mat questions =
      screenshot(display, sim + " --screenshot-screen questionnaire --after-frames 5",
                 dir / "questionnaire.png");
  // Four chosen Likert answers, one blue square each, besides the (disabled) Submit button.
  EXPECT_GT(count_color(questions, 40, 110, 200), 4 * 1500);
  EXPECT_GT(count_bright(questions), 5000);

  const cv::Mat thanks =
      screenshot(display, sim + " --screenshot-screen thanks --after-frames 3", dir / "thanks.png");
  EXPECT_GT(count_bright(thanks), 3000);
  EXPECT_EQ(count_color(thanks, 40, 110, 200), 0);
  EXPECT_EQ(count_color(thanks, 40, 200, 90), 0);

  // The dashboard over the participant view: its plots and table (dark grey frame), the phase-B
  // points in orange.
  const cv::Mat dash =
      screenshot(display, sim + " --dashboard --screenshot-screen thanks --after-frames 3",
                 dir / "dashboard.png");
  EXPECT_GT(count_color(dash, 250, 140, 40, 20), 20);

  // A screen this session never shows (no camera, so no calibration): once the session has
  // ended, an error saying so, status 2, and no picture.
  const auto never = dir / "calibration.png";
  const auto r = run_mimi(
      sim + " --screenshot-screen calibration --after-frames 3 --screenshot " + never.string(),
      display.env());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("the calibration screen did not show for 3 frames"), std::string::npos)
      << r.err;
  EXPECT_FALSE(std::filesystem::exists(never));
}

// The English participant texts, to translate some of.
nlohmann::json english_texts() {
  std::ifstream english(std::string(MIMI_SOURCE_DIR) + "/assets/participant_texts_en.json");
  return nlohmann::json::parse(english);
}

// The session's config, as its recording in data keeps it.
nlohmann::json recorded_config(const std::filesystem::path& data) {
  for (const auto& f : std::filesystem::directory_iterator(data))
    if (f.path().extension() == ".sqlite")
      return Recorder::open(f.path().string()).session().config;
  return nullptr;
}

// A participant who needs larger type, or a monitor far away: the participant's text and its
// layout grow with the config's text_scale (or --text-scale), and the recording keeps the size.
TEST(StudyGui, TheParticipantsTextGrowsWithItsScaleAndTheRecordingKeepsIt) {
  VirtualDisplay display(1920, 1200);
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_text_scale");
  const std::string config = write_short_config(dir, R"(, "text_scale": 1.5)");
  const auto shot = [&](const std::string& name, const std::string& extra) {
    return screenshot(display,
                      "study --drive sim --config " + config + " --data-dir " +
                          (dir / name).string() + " --width 1920 --height 1200" + extra +
                          " --screenshot-screen instructions --after-frames 3",
                      dir / (name + ".png"));
  };
  const cv::Mat usual = shot("usual", " --text-scale 1"), from_config = shot("config", ""),
                twice = shot("twice", " --text-scale 2");
  ASSERT_FALSE(usual.empty() || from_config.empty() || twice.empty());
  // Text and the Start button cover about scale^2 times the pixels (the button in either colour:
  // the pointer, at the display's centre, may be over it).
  const auto start_button = [](const cv::Mat& shot) {
    return count_color(shot, 40, 110, 200) + count_color(shot, 60, 135, 230);
  };
  const double text = count_bright(usual), button = start_button(usual);
  EXPECT_GT(count_bright(from_config), 1.8 * text);
  EXPECT_LT(count_bright(from_config), 2.7 * text);
  EXPECT_GT(count_bright(twice), 3.2 * text);
  EXPECT_GT(start_button(twice), 3.2 * button);
  EXPECT_EQ(recorded_config(dir / "usual")["text_scale"], 1.0);
  EXPECT_EQ(recorded_config(dir / "config")["text_scale"], 1.5);
  EXPECT_EQ(recorded_config(dir / "twice")["text_scale"], 2.0);
}

// The recording's text_scale events, in order.
std::vector<nlohmann::json> text_scale_events(const std::string& recording) {
  std::vector<nlohmann::json> out;
  for (const auto& [kind, detail] : Recorder::open(recording).events())
    if (kind == "text_scale") out.push_back(nlohmann::json::parse(detail));
  return out;
}

// A participant who cannot read the instructions: the experimenter enlarges the text from the
// dashboard there and then; it is recorded, and a resumed session keeps it unless --text-scale
// says otherwise.
TEST(StudyGui, TheDashboardChangesTheParticipantsTextSizeAndAResumedSessionKeepsIt) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_text_scale_live");
  const std::string config = write_short_config(dir);
  const auto data = dir / "data";
  {
    BackgroundStudy app(
        display, dir,
        "--start --device mouse --dashboard --config " + config + " --data-dir " + data.string());
    // The dashboard's "Text size" list, right of Abort (1280x800 window), opened once the app
    // draws at its pace; then its seventh entry, 200% (after 50% to 175%).
    ASSERT_TRUE(app.wait_for_window("mousemove --window %1 1070 81")) << app.output();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ASSERT_EQ(app.xdotool("click 1"), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    ASSERT_EQ(app.xdotool("search --name '^MIMI Studio$' mousemove --window %1 1010 289 click 1"),
              0);
    std::this_thread::sleep_for(std::chrono::milliseconds(600));
    EXPECT_TRUE(app.close());
  }
  const std::string recording = wait_for_recording(data, [](const Recorder&) { return true; });
  ASSERT_FALSE(recording.empty());
  std::vector<nlohmann::json> changes = text_scale_events(recording);
  ASSERT_EQ(changes.size(), 1u);
  EXPECT_EQ(changes[0], nlohmann::json({{"scale", 2.0}, {"was", 1.0}, {"by", "dashboard"}}));

  const std::string at_instructions = " --screenshot-screen instructions --after-frames 3";
  const cv::Mat usual = screenshot(display,
                                   "study --start --device mouse --config " + config +
                                       " --data-dir " + (dir / "usual").string() + at_instructions,
                                   dir / "usual.png");
  const cv::Mat resumed =
      screenshot(display, "study --resume " + recording + at_instructions, dir / "resumed.png");
  ASSERT_FALSE(usual.empty() || resumed.empty());
  EXPECT_GT(count_bright(resumed), 3.0 * count_bright(usual));  // about 2^2 times the pixels
  const cv::Mat back =
      screenshot(display, "study --resume " + recording + " --text-scale 1" + at_instructions,
                 dir / "back.png");
  ASSERT_FALSE(back.empty());
  EXPECT_LT(count_bright(back), 1.2 * count_bright(usual));
  changes = text_scale_events(recording);
  ASSERT_EQ(changes.size(), 2u);
  EXPECT_EQ(changes[1], nlohmann::json({{"scale", 1.0}, {"was", 2.0}, {"by", "option"}}));
}

// The experimenter pauses at the instructions: the participant sees that the session is paused,
// and no Start button to press meanwhile.
TEST(StudyGui, APauseShowsOnTheParticipantsScreen) {
  VirtualDisplay display(1920, 1080);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_paused");
  const std::string config = write_short_config(dir);
  const auto png = dir / "paused.png";
  {
    BackgroundStudy app(display, dir,
                        "--start --device mouse --dashboard-window --config " + config +
                            " --data-dir " + (dir / "data").string() +
                            " --screenshot-screen paused --after-frames 3 --screenshot " +
                            png.string());
    ASSERT_TRUE(app.wait_for_window("mousemove --window %1 100 100")) << app.output();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    // Pause, the first control of the dashboard's own window.
    ASSERT_EQ(app.xdotool("search --name 'experimenter dashboard' mousemove --window %1 70 30 "
                          "click 1"),
              0);
    for (int i = 0; i < 100 && !std::filesystem::exists(png); ++i)
      std::this_thread::sleep_for(std::chrono::milliseconds(100));
    EXPECT_TRUE(app.close());
  }
  const cv::Mat paused = cv::imread(png.string());
  ASSERT_FALSE(paused.empty()) << "the paused screen did not show";
  const cv::Mat instructions = screenshot(display,
                                          "study --start --device mouse --config " + config +
                                              " --data-dir " + (dir / "other").string() +
                                              " --screenshot-screen instructions --after-frames 3",
                                          dir / "instructions.png");
  ASSERT_FALSE(instructions.empty());
  const auto start_button = [](const cv::Mat& shot) {
    return count_color(shot, 40, 110, 200) + count_color(shot, 60, 135, 230);
  };
  EXPECT_GT(start_button(instructions), 1000);
  EXPECT_LT(start_button(paused), 20);
  EXPECT_GT(count_bright(paused), 500);  // its title and line
}

// With rest_every_blocks the participant rests between blocks until pressing Start; each rest is
// recorded with its length.
TEST(StudyGui, RestsBetweenBlocksWaitForTheParticipantAndAreRecorded) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_rest");
  const std::string config = write_short_config(
      dir, R"(, "practice_episodes": 1, "episodes_per_block": 2, "phase_b_interfaces": 2,
    "estimator_steps": 50, "step_period_ms": 2, "rest_every_blocks": 1)");
  const cv::Mat rest =
      screenshot(display,
                 "study --drive sim --config " + config + " --data-dir " + (dir / "shot").string() +
                     " --screenshot-screen rest --after-frames 3",
                 dir / "rest.png");
  ASSERT_FALSE(rest.empty());
  EXPECT_GT(count_color(rest, 40, 110, 200) + count_color(rest, 60, 135, 230), 1000);  // Start
  EXPECT_GT(count_bright(rest), 1000);
  // A whole session (practice, A0, A1, B0, B1): rests after A0 and B0.
  const auto data = dir / "data";
  const auto r = run_mimi("study --drive sim --config " + config + " --data-dir " + data.string() +
                              " --exit-when-done --json",
                          display.env());
  ASSERT_EQ(r.status, 0) << r.err;
  const std::string recording = nlohmann::json::parse(r.out)["recording"];
  int rests = 0;
  for (const auto& [kind, detail] : Recorder::open(recording).events()) rests += kind == "rest";
  EXPECT_EQ(rests, 2);
}

// The lander's keyboard device: a key held down is its command dimension at +1 (D: the first),
// its pair's other key -1 (S: the second), and the command rests at 0 once they are let go.
TEST(StudyGui, KeysHeldDownAreTheLandersCommand) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_keyboard");
  std::ofstream(dir / "lander.json")
      << R"({"task": "lander", "practice_episodes": 1, "episodes_per_block": 1,
    "phase_a_interfaces": 1, "phase_b_interfaces": 0, "n_initial": 0, "step_period_ms": 4,
    "estimator_steps": 50, "estimator_seeds": 1})";
  const auto data = dir / "data";
  BackgroundStudy app(display, dir,
                      "--start --device keyboard --config " + (dir / "lander.json").string() +
                          " --data-dir " + data.string());
  ASSERT_TRUE(app.wait_for_window("windowfocus --sync %1")) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // The practice with D and S held from before its start to well after its end (held so, the
  // lander crashes in 75 steps, 0.3 s), then phase A's episode with no key down.
  ASSERT_EQ(app.xdotool("keydown d keydown s sleep 0.2 key space sleep 1.5 keyup d keyup s", 10),
            0);
  ASSERT_FALSE(wait_for_committed_episode(data).empty()) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(app.xdotool("key space"), 0);
  const std::string recording = wait_for_committed_episode(data, 2);
  EXPECT_TRUE(app.close());
  ASSERT_FALSE(recording.empty()) << app.output();
  const Recorder r = Recorder::open(recording);
  const auto commands = [&](int block) {
    std::map<std::vector<double>, int> count;
    const EpisodeRecord e = r.episodes(r.blocks().at(block).id, true).at(0);
    for (const StepRecord& step : e.steps)
      ++count[std::vector<double>(step.command.data(), step.command.data() + step.command.size())];
    return count;
  };
  // Both keys went down before the practice episode and up after it; none was down in phase A.
  const auto held = commands(0), resting = commands(1);
  ASSERT_EQ(held.size(), 1u);
  EXPECT_EQ(held.begin()->first, (std::vector<double>{1, -1, 0, 0}));
  EXPECT_GT(held.begin()->second, 20);
  ASSERT_EQ(resting.size(), 1u);
  EXPECT_EQ(resting.begin()->first, (std::vector<double>{0, 0, 0, 0}));
}

// `mimi study` arguments for a person with the mouse, recording to data: phase A alone, of
// one-episode blocks (two, unless extra says otherwise), with no practice.
std::string phase_a_with_a_person(const std::filesystem::path& dir,
                                  const std::filesystem::path& data, const std::string& extra) {
  const std::string config = write_short_config(
      dir, R"(, "practice_episodes": 0, "episodes_per_block": 1, "phase_b_interfaces": 0,
    "n_initial": 0, "estimator_steps": 50, "step_period_ms": 2)" +
               extra);
  return "--start --device mouse --config " + config + " --data-dir " + data.string();
}

// Clicks the dashboard's Start for the participant (its own 640-wide window) until the phase's
// first block has its score, which the questionnaire follows; that recording, "" if none came
// within 60 tries or a click failed.
std::string start_phase_from_dashboard(const BackgroundStudy& app,
                                       const std::filesystem::path& data) {
  for (int i = 0; i < 60; ++i) {
    if (app.click("experimenter dashboard", 320, 110) != 0) return "";
    const std::string recording = wait_for_recording(
        data,
        [](const Recorder& r) {
          const auto blocks = r.blocks();
          return !blocks.empty() && blocks[0].mi.has_value();
        },
        3);
    if (!recording.empty()) return recording;
  }
  return "";
}

// Where a questionnaire form is drawn in a window (named for xdotool's search).
struct FormPlaces {
  std::string window;
  std::function<std::pair<int, int>(int row, int value)> choice;
  std::pair<int, int> strategy, submit;
};

// Answers the questionnaire with the pointer and keyboard, as a person does, once recording's
// block has its score: the four statements' answers, the last after a Submit of the form without
// it (which must not be recorded), then the strategy typed in and Submit. Returns the recording,
// once it holds the answers ("" if it does not within 10 s).
std::string answer_questionnaire(const BackgroundStudy& app, const std::filesystem::path& data,
                                 const std::string& recording, const FormPlaces& form,
                                 const std::array<int, 4>& likert, const std::string& strategy) {
  // The form shows after the between-block screen (0.5 s), which may outlast the scoring; it
  // takes clicks from its second frame (slow under ASan).
  EXPECT_TRUE(app.logs("the participant's screen shows the questionnaire", 30)) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  const auto click = [&](std::pair<int, int> at) {
    return app.click(form.window, at.first, at.second);
  };
  for (int row = 0; row < 3; ++row) {
    EXPECT_EQ(click(form.choice(row, likert[row])), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(150));
  }
  EXPECT_EQ(click(form.submit), 0);  // the last statement unanswered: nothing happens
  std::this_thread::sleep_for(std::chrono::milliseconds(700));
  EXPECT_TRUE(Recorder::open(recording).questionnaires().empty());
  EXPECT_EQ(click(form.choice(3, likert[3])), 0);
  // The keyboard goes to the window with the focus, which a window manager gives on a click.
  EXPECT_EQ(app.xdotool("search --name '" + form.window + "' windowfocus --sync %1"), 0);
  EXPECT_EQ(click(form.strategy), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(app.xdotool("type --delay 40 '" + strategy + "'"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  EXPECT_EQ(click(form.submit), 0);
  return wait_for_recording(data, [](const Recorder& r) { return !r.questionnaires().empty(); });
}

// Starts the phase of phase_a_with_a_person with Space and waits for its first block's score,
// which the questionnaire follows: that recording, "" if none came.
std::string start_the_phase_until_its_questionnaire(const BackgroundStudy& app,
                                                    const std::filesystem::path& data) {
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  if (app.xdotool("key space") != 0) return "";
  return wait_for_recording(data, [](const Recorder& r) {
    const auto blocks = r.blocks();
    return !blocks.empty() && blocks[0].mi.has_value();
  });
}

// A person answers the questionnaire with the real pointer and keyboard: a form missing an answer
// is not submitted, a whole one is recorded as given. A participant without a mouse answers from
// the keyboard alone: 1 to 7 answer the statement and move to the next, Up and Down move between
// them, Down from the last goes into the answer and Enter leaves it, Enter submits once every
// statement is answered.
TEST(StudyGui, APersonAnswersTheQuestionnaireWithThePointerOrTheKeyboardAlone) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_questionnaire_person");
  // A session of one phase-A block, its questionnaire answered by `answer` (which returns the
  // recording once it holds the answers, else ""): the answers recorded.
  using Answer = std::function<std::string(const BackgroundStudy&, const std::filesystem::path&,
                                           const std::string&)>;
  const auto recorded = [&](const std::string& name, const Answer& answer) {
    const auto data = dir / name;
    BackgroundStudy app(
        display, dir,
        phase_a_with_a_person(dir, data, R"(, "phase_a_interfaces": 1, "order": "AB")"));
    std::vector<QuestionnaireRecord> answers;
    EXPECT_TRUE(app.wait_for_window("mousemove --window %1 840 400")) << app.output();
    const std::string recording = start_the_phase_until_its_questionnaire(app, data);
    EXPECT_FALSE(recording.empty()) << app.output();
    const std::string answered = recording.empty() ? "" : answer(app, data, recording);
    EXPECT_TRUE(app.close());
    EXPECT_FALSE(answered.empty()) << "no questionnaire recorded: " << app.output();
    if (!answered.empty()) answers = Recorder::open(answered).questionnaires();
    return answers;
  };

  // Where the 1280x800 window draws the form: the Likert rows, the strategy box, Submit.
  const FormPlaces form{"^MIMI Studio$",
                        [](int row, int value) {
                          constexpr int kRowY[4] = {176, 241, 319, 384};
                          return std::pair{808 + (value - 1) * 59, kRowY[row]};
                        },
                        {640, 520},
                        {640, 650}};
  // Longer than the box is wide: the box wraps it, the answer is as typed.
  const std::string strategy =
      "first straight at the target, then a little to the right of it, and after a few rounds "
      "that felt natural";
  const auto by_pointer =
      recorded("pointer", [&](const BackgroundStudy& app, const std::filesystem::path& data,
                              const std::string& recording) {
        return answer_questionnaire(app, data, recording, form, {7, 5, 2, 6}, strategy);
      });
  ASSERT_EQ(by_pointer.size(), 1u);
  EXPECT_EQ(by_pointer[0].phase, "A");
  EXPECT_EQ(by_pointer[0].likert, (std::vector<int>{7, 5, 2, 6}));
  EXPECT_EQ(by_pointer[0].text, strategy);

  const auto by_keys = recorded("keys", [](const BackgroundStudy& app,
                                           const std::filesystem::path& data, const std::string&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the form shows
    // Each key held over a frame: ImGui misses one pressed and released between two.
    const auto keys = [&](std::initializer_list<const char*> names) {
      for (const char* k : names)
        if (app.xdotool(std::string("keydown ") + k + " sleep 0.12 keyup " + k + " sleep 0.1") != 0)
          return false;
      return true;
    };
    // Down from the last statement goes into the answer; Escape leaves it and keeps the text;
    // a smaller window (the form stacked, the answer scrolled away) leaves it the keys, and so
    // does the experimenter's F2 (the dashboard shown over it); Tab is a space; Enter leaves it
    // (and does not submit: the last statement is answered after it).
    if (!keys({"Return", "4", "6", "Up", "5", "1", "Return", "7", "Down"}) ||
        app.xdotool("type --delay 40 'aimed 2 the'") != 0 || !keys({"Escape", "Down"}) ||
        app.xdotool("search --name '^MIMI Studio$' windowsize %1 700 500 sleep 0.5") != 0 ||
        app.xdotool("type --delay 40 ' right'") != 0 || !keys({"F2", "Tab"}) ||
        app.xdotool("type --delay 40 'x'") != 0 || !keys({"Return", "Up", "3", "Return"}))
      return std::string();
    return wait_for_recording(data, [](const Recorder& r) { return !r.questionnaires().empty(); });
  });
  ASSERT_EQ(by_keys.size(), 1u);  // the early Enters, with answers missing, submitted nothing
  EXPECT_EQ(by_keys[0].likert, (std::vector<int>{4, 5, 1, 3}));
  EXPECT_EQ(by_keys[0].text, "aimed 2 the right x");
  // The pointer, then the keys: a digit answers the statement after the one clicked.
  const auto mixed = recorded("mixed", [&](const BackgroundStudy& app,
                                           const std::filesystem::path& data, const std::string&) {
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));  // the form shows
    const auto [x, y] = form.choice(0, 3);
    if (app.click(form.window, x, y) != 0 ||
        app.xdotool("search --name '^MIMI Studio$' windowfocus --sync %1") != 0)
      return std::string();
    for (const char* k : {"5", "6", "2"})
      if (app.xdotool(std::string("keydown ") + k + " sleep 0.12 keyup " + k + " sleep 0.1") != 0)
        return std::string();
    if (app.click(form.window, form.strategy.first, form.strategy.second) != 0 ||
        app.xdotool("type --delay 40 'mixed'") != 0 ||
        app.click(form.window, form.submit.first, form.submit.second) != 0)
      return std::string();
    return wait_for_recording(data, [](const Recorder& r) { return !r.questionnaires().empty(); });
  });
  ASSERT_EQ(mixed.size(), 1u);
  EXPECT_EQ(mixed[0].likert, (std::vector<int>{3, 5, 6, 2}));
}

// The experimenter passes the instructions and the rest from the dashboard's own window, for a
// participant who cannot reach the Start button; each time is recorded.
TEST(StudyGui, TheExperimenterStartsThePhaseAndEndsTheRestFromTheDashboard) {
  VirtualDisplay display(1920, 1080);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_experimenter_start");
  const auto data = dir / "data";
  BackgroundStudy app(
      display, dir,
      phase_a_with_a_person(dir, data, R"(, "rest_every_blocks": 1)") + " --dashboard-window");
  ASSERT_TRUE(app.wait_for_dashboard_window()) << app.output();
  std::string recording;
  for (int i = 0; i < 60 && recording.empty(); ++i) {
    // The button under the dashboard's note line, there while the participant's Start is.
    ASSERT_EQ(app.click("experimenter dashboard", 320, 110), 0);
    recording = wait_for_recording(
        data, [](const Recorder& r) { return r.episode_count() >= 2; }, 3);
  }
  EXPECT_TRUE(app.close());
  ASSERT_FALSE(recording.empty()) << "the session did not go on: " << app.output();
  std::vector<std::string> screens;
  for (const auto& [kind, detail] : Recorder::open(recording).events())
    if (kind == "experimenter_start") screens.push_back(nlohmann::json::parse(detail)["screen"]);
  EXPECT_EQ(screens, (std::vector<std::string>{"instructions", "rest"}));
}

// The experimenter answers the questionnaire from the dashboard's own window, for a participant
// who cannot use the screen: an incomplete form is not submitted, a whole one is recorded as
// given, and so is who submitted it.
TEST(StudyGui, TheExperimenterAnswersTheQuestionnaireForTheParticipantFromTheDashboard) {
  VirtualDisplay display(1920, 1080);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_experimenter_questionnaire");
  const auto data = dir / "data";
  BackgroundStudy app(
      display, dir,
      phase_a_with_a_person(dir, data, R"(, "phase_a_interfaces": 1, "order": "AB")") +
          " --dashboard-window");
  ASSERT_TRUE(app.wait_for_dashboard_window()) << app.output();
  // The phase starts from the dashboard too; the questionnaire follows the block's score.
  const std::string recording = start_phase_from_dashboard(app, data);
  ASSERT_FALSE(recording.empty()) << app.output();
  // Where the 640x900 dashboard draws the form: a row of seven choices under each statement, the
  // strategy box, Submit.
  const FormPlaces form{"experimenter dashboard",
                        [](int row, int value) {
                          return std::pair{32 + (value - 1) * 57, 174 + 68 * row};
                        },
                        {320, 465},
                        {320, 524}};
  const std::string answered =
      answer_questionnaire(app, data, recording, form, {2, 3, 4, 1}, "it blinked twice");
  EXPECT_TRUE(app.close());
  ASSERT_FALSE(answered.empty()) << "no questionnaire recorded: " << app.output();
  const Recorder r = Recorder::open(answered);
  const QuestionnaireRecord q = r.questionnaires().at(0);
  EXPECT_EQ(q.phase, "A");
  EXPECT_EQ(q.likert, (std::vector<int>{2, 3, 4, 1}));
  EXPECT_EQ(q.text, "it blinked twice");
  std::vector<std::string> phases;
  for (const auto& [kind, detail] : r.events())
    if (kind == "experimenter_questionnaire")
      phases.push_back(nlohmann::json::parse(detail)["phase"]);
  EXPECT_EQ(phases, (std::vector<std::string>{"A"}));
  // The exported answers say who gave them.
  const auto exported = run_mimi("export " + answered + " --out " + (dir / "csv").string());
  ASSERT_EQ(exported.status, 0) << exported.err;
  const testing::CsvTable answers = testing::read_csv(dir / "csv" / "questionnaire.csv");
  ASSERT_EQ(answers.rows.size(), 5u);
  for (std::size_t row = 0; row < 5; ++row)
    EXPECT_EQ(answers.at(row, "submitted_by"), "experimenter");
}

// The column ranges of img that hold bright pixels, a gap narrower than min_gap joined: the words
// of a line of text.
std::vector<cv::Range> bright_runs(const cv::Mat& img, int min_gap) {
  std::vector<cv::Range> runs;
  for (int x = 0; x < img.cols; ++x) {
    if (count_bright(img.col(x)) == 0) continue;
    if (!runs.empty() && x - runs.back().end < min_gap)
      runs.back().end = x + 1;
    else
      runs.push_back({x, x + 1});
  }
  return runs;
}

// A strategy typed right to left on the dashboard reads right to left there, as on the
// participant's screen: both draw it from the right edge of the box, in its own letters (a
// glyph the participant's font lacked would be a '?').
TEST(StudyGui, AStrategyTypedRightToLeftOnTheDashboardReadsRightToLeftOnBothScreens) {
  VirtualDisplay display(1920, 1080);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_dashboard_rtl");
  const auto data = dir / "data";
  const auto participant_png = dir / "participant.png", dashboard_png = dir / "dashboard.png";
  // The pictures are taken once the questionnaire has shown for 600 frames (10 s or more): time
  // to type the answer.
  BackgroundStudy app(display, dir,
                      phase_a_with_a_person(dir, data, R"(, "phase_a_interfaces": 1)") +
                          " --dashboard-window --screenshot-screen questionnaire --after-frames "
                          "600 --screenshot " +
                          participant_png.string() + " --dashboard-screenshot " +
                          dashboard_png.string());
  ASSERT_TRUE(app.wait_for_dashboard_window()) << app.output();
  const std::string recording = start_phase_from_dashboard(app, data);
  ASSERT_FALSE(recording.empty()) << app.output();
  // The form shows after the block's score and the between-block screen.
  ASSERT_TRUE(app.logs("the participant's screen shows the questionnaire", 30)) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(app.xdotool("search --name 'experimenter dashboard' windowfocus --sync %1"), 0);
  ASSERT_EQ(app.click("experimenter dashboard", 320, 465), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  // xdotool types a letter the keymap lacks by binding it to a spare key for a moment; under ASan
  // (frames of up to 250 ms) the Hebrew word once came out as question marks, likely read after
  // that moment, so the letters go slowly.
  ASSERT_EQ(app.xdotool("type --delay 500 'שלום \?\?\?\?'"), 0);
  EXPECT_TRUE(app.exits(90)) << "no pictures within 90 s: " << app.output();
  // Bright text pixels of a box: left half, right half.
  const auto halves = [](const cv::Mat& box) {
    return std::pair{count_bright(box(cv::Rect(0, 0, box.cols / 2, box.rows))),
                     count_bright(box(cv::Rect(box.cols / 2, 0, box.cols / 2, box.rows)))};
  };
  const cv::Mat dashboard = cv::imread(dashboard_png.string());
  ASSERT_FALSE(dashboard.empty()) << app.output();
  const auto [dash_left, dash_right] = halves(dashboard(cv::Rect(20, 435, 590, 60)));
  EXPECT_GT(dash_right, 20) << "nothing typed on the dashboard";
  EXPECT_EQ(dash_left, 0) << "drawn from the left";
  const cv::Mat participant = cv::imread(participant_png.string());
  ASSERT_FALSE(participant.empty());
  const cv::Mat box = participant(cv::Rect(100, 480, 1090, 80));
  const auto [left, right] = halves(box);
  EXPECT_GT(right, 20) << "the participant's screen does not show it";
  EXPECT_EQ(left, 0);
  // Two words: the Hebrew one must not look like the question marks (as '?' the two drew 181
  // and 180 bright pixels; as typed, 236 and 181).
  const std::vector<cv::Range> words = bright_runs(box, 8);
  ASSERT_EQ(words.size(), 2u);
  const int a = count_bright(box.colRange(words[0])), b = count_bright(box.colRange(words[1]));
  EXPECT_GT(std::abs(a - b), std::max(a, b) / 10) << "its letters are drawn as '?'";
}

// A person ends the rest with the space bar, but not before the config's rest_min_seconds.
TEST(StudyGui, APersonEndsARestWithTheSpaceBarOnceItsShortestLengthHasPassed) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_rest_person");
  const auto data = dir / "data";
  // Two blocks, and a rest of at least 2 s after the first.
  BackgroundStudy app(
      display, dir,
      phase_a_with_a_person(dir, data, R"(, "rest_every_blocks": 1, "rest_min_seconds": 2)"));
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 840 400")) << app.output();
  // The space bar every 0.3 s: it starts the phase, and ends the rest once it may.
  std::string recording;
  for (int i = 0; i < 60 && recording.empty(); ++i) {
    ASSERT_EQ(app.xdotool("key space"), 0);
    recording = wait_for_recording(
        data, [](const Recorder& r) { return r.episode_count() >= 2; }, 3);
  }
  EXPECT_TRUE(app.close());
  ASSERT_FALSE(recording.empty()) << "the rest did not end: " << app.output();
  double rest_seconds = -1;
  for (const auto& [kind, detail] : Recorder::open(recording).events())
    if (kind == "rest") rest_seconds = nlohmann::json::parse(detail)["seconds"];
  EXPECT_GE(rest_seconds, 2.0);
  EXPECT_LT(rest_seconds, 4.0);
}

TEST(StudyGui, ATranslationIsWhatTheParticipantReadsAndWhatIsRecorded) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_translation");
  nlohmann::json texts = english_texts();
  texts["thanks_title"] = "Vielen Dank, Łukasz!";         // Latin Extended-A
  texts["thanks_text"] = "Сессия завершена. 감사합니다";  // Cyrillic, Hangul
  texts["likert_1"] = "Ich hatte die Kontrolle";
  texts["strategy_question"] = "Wie sind Sie vorgegangen?";
  texts["get_ready"] = "準備";                 // from the CJK fallback font
  texts["block_done"] = "ሀ {block}/{blocks}";  // Ethiopic: in no font here, warned of
  texts["stopped_text"] = "שלום {recording}";  // Hebrew: drawn right to left
  texts["practice_title"] = "تمرين";           // Arabic: joined, from DejaVu Sans
  std::ofstream(dir / "texts_de.json") << texts.dump();
  const std::string config =
      write_short_config(dir, R"(, "practice_episodes": 1, "episodes_per_block": 2,
    "phase_a_interfaces": 1, "phase_b_interfaces": 1, "n_initial": 1, "estimator_steps": 100,
    "participant_texts": "texts_de.json")");
  const auto data = dir / "data";
  const auto png = dir / "thanks.png";
  const auto r =
      run_mimi("study --drive sim --config " + config + " --data-dir " + data.string() +
                   " --screenshot-screen thanks --after-frames 3 --screenshot " + png.string(),
               display.env());
  ASSERT_EQ(r.status, 0) << r.err;
  ASSERT_TRUE(std::filesystem::exists("/usr/share/fonts/truetype/wqy/wqy-microhei.ttc"))
      << "fonts-wqy-microhei is missing: run scripts/setup";
  EXPECT_EQ(r.err.find("participant text 'get_ready'"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("participant text 'block_done' has characters the font cannot show "
                       "(U+1200)"),
            std::string::npos)
      << r.err;
  for (const std::string key : {"thanks_title", "stopped_text", "practice_title"})
    EXPECT_EQ(r.err.find("participant text '" + key + "'"), std::string::npos) << r.err;
  EXPECT_GT(count_bright(cv::imread(png.string())), 3000);

  std::string recording;
  for (const auto& f : std::filesystem::directory_iterator(data))
    if (f.path().extension() == ".sqlite") recording = f.path().string();
  const Recorder rec = Recorder::open(recording);
  ASSERT_EQ(rec.questionnaires().size(), 2u);
  for (const QuestionnaireRecord& q : rec.questionnaires()) {
    EXPECT_EQ(q.question(0), "Ich hatte die Kontrolle");
    EXPECT_EQ(q.question(1), "The system responded to my input in the way that I expected");
    EXPECT_EQ(q.question(4), "Wie sind Sie vorgegangen?");
  }
  EXPECT_EQ(rec.session().config["participant_texts"]["thanks_title"], "Vielen Dank, Łukasz!");
}

// The Likert buttons of a questionnaire screenshot, a row each from the top: where the chosen
// (blue) button is, and how many unchosen (grey) buttons lie left of it in its row.
struct LikertRow {
  int chosen_x = 0;
  int grey_left = 0;
};
std::vector<LikertRow> likert_rows(const cv::Mat& bgr) {
  const auto boxes = [&](int r, int g, int b) {
    cv::Mat mask, labels, stats, centroids;
    cv::inRange(bgr, cv::Scalar(b - 12, g - 12, r - 12), cv::Scalar(b + 12, g + 12, r + 12), mask);
    const int n = cv::connectedComponentsWithStats(mask, labels, stats, centroids);
    std::vector<cv::Rect> out;
    for (int i = 1; i < n; ++i) {
      const cv::Rect box(stats.at<int>(i, cv::CC_STAT_LEFT), stats.at<int>(i, cv::CC_STAT_TOP),
                         stats.at<int>(i, cv::CC_STAT_WIDTH), stats.at<int>(i, cv::CC_STAT_HEIGHT));
      if (box.width > 30 && box.width < 80 && std::abs(box.width - box.height) < 6)
        out.push_back(box);  // a square button, not the Submit button or the answer field
    }
    std::sort(out.begin(), out.end(),
              [](const cv::Rect& a, const cv::Rect& b) { return a.y < b.y; });
    return out;
  };
  std::vector<LikertRow> rows;
  const std::vector<cv::Rect> grey = boxes(50, 52, 60);
  for (const cv::Rect& blue : boxes(40, 110, 200)) {
    LikertRow row{blue.x + blue.width / 2, 0};
    for (const cv::Rect& g : grey) row.grey_left += std::abs(g.y - blue.y) < 5 && g.x < blue.x;
    rows.push_back(row);
  }
  return rows;
}

// Statements written right to left mirror the questionnaire: the scale on the left, running from
// 1 at its right to 7 at its left, so the same answers sit mirrored.
TEST(StudyGui, AQuestionnaireWrittenRightToLeftRunsItsScaleFromTheRight) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_likert_rtl");
  nlohmann::json texts = english_texts();
  texts["likert_1"] = "הייתה לי שליטה";
  std::filesystem::create_directories(dir / "he");
  std::ofstream(dir / "he" / "texts_he.json") << texts.dump();
  const std::string short_protocol = R"(, "practice_episodes": 1, "episodes_per_block": 2,
    "phase_a_interfaces": 1, "phase_b_interfaces": 1, "n_initial": 1, "estimator_steps": 100)";
  const auto shot = [&](const std::string& name, const std::string& extra) {
    std::filesystem::create_directories(dir / name);
    const std::string config = write_short_config(dir / name, short_protocol + extra);
    return screenshot(display,
                      "study --drive sim --config " + config + " --data-dir " +
                          (dir / name / "data").string() +
                          " --screenshot-screen questionnaire --after-frames 5",
                      dir / (name + ".png"));
  };
  const std::vector<LikertRow> en = likert_rows(shot("en", "")),
                               he = likert_rows(
                                   shot("he", R"(, "participant_texts": "texts_he.json")"));
  ASSERT_EQ(en.size(), 4u);
  ASSERT_EQ(he.size(), 4u);
  for (int row = 0; row < 4; ++row) {  // the simulated participant answers the same both times
    EXPECT_GT(en[row].chosen_x, 640) << row;  // the scale right of the statements
    EXPECT_LT(he[row].chosen_x, 640) << row;  // left of them
    EXPECT_EQ(he[row].grey_left, 6 - en[row].grey_left) << row;
  }
}

TEST(StudyGui, ADataFolderInAnyScriptIsDrawnOnTheSetupScreen) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_path_glyphs");
  // Two names that differ only in a CJK character: drawn as '?' they would look the same.
  std::vector<cv::Mat> shots;
  for (const std::string name : {"数据", "数字"}) {
    std::filesystem::create_directories(dir / name);
    shots.push_back(screenshot(display,
                               "study --data-dir " + (dir / name).string() + " --after-frames 3",
                               dir / ("setup_" + std::to_string(shots.size()) + ".png")));
  }
  ASSERT_EQ(shots[0].size(), shots[1].size());
  EXPECT_GT(cv::norm(shots[0], shots[1], cv::NORM_L1), 0.0);
}

TEST(StudyGui, ReplayViewerDrawsTheTaskWithCommandAndAction) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_replay");
  const std::string config = write_short_config(dir);
  const auto sim =
      run_mimi("sim --config " + config + " --seed 2 --out " + (dir / "s.sqlite").string());
  ASSERT_EQ(sim.status, 0) << sim.err;
  const cv::Mat replay = screenshot(
      display, "replay " + (dir / "s.sqlite").string() + " --episode 4 --frame 5 --after-frames 3",
      dir / "replay.png");
  EXPECT_GT(count_color(replay, 40, 200, 90), 1000);      // the target
  EXPECT_GT(count_color(replay, 240, 180, 40), 300);      // the command arrow and bars
  EXPECT_GT(count_color(replay, 90, 160, 255, 15), 300);  // the action arrow and bars

  // A damaged step (edited by hand, say) keeps its episode from being shown, and says so there;
  // the block's other episodes still play.
  const std::string damaged = (dir / "damaged.sqlite").string();
  std::filesystem::copy_file(dir / "s.sqlite", damaged);
  ASSERT_EQ(testing::exec_sql(damaged,
                              "UPDATE steps SET state = '[0.5]' WHERE episode_id = 4 AND "
                              "t = 2"),
            1);
  const cv::Mat broken = screenshot(display, "replay " + damaged + " --episode 4 --after-frames 3",
                                    dir / "broken.png");
  EXPECT_EQ(count_color(broken, 40, 200, 90), 0);     // no task drawn
  EXPECT_GT(count_color(broken, 240, 180, 40), 100);  // the amber line that says why
  const cv::Mat next =
      screenshot(display, "replay " + damaged + " --episode 5 --after-frames 3", dir / "next.png");
  EXPECT_GT(count_color(next, 40, 200, 90), 1000);
}

TEST(StudyGui, RealPointerSteersTheCursorThroughTheRotation) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_pointer");
  // Practice through a quarter turn: the pointer right of centre must move the cursor up.
  const std::string config = write_quarter_turn_practice_config(dir);
  const auto data = dir / "data";
  BackgroundStudy app(display, dir,
                      "--start --device mouse --config " + config + " --data-dir " + data.string());
  // Put the pointer 200 px right of the centre and press Start (space).
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 840 400")) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(app.xdotool("key space"), 0);
  // The practice episode (300 steps of 4 ms) is committed within a few seconds.
  const std::string recording = wait_for_committed_episode(data);
  EXPECT_TRUE(app.close()) << "the app did not close within 15 s of SIGTERM";
  ASSERT_FALSE(recording.empty()) << app.output();
  const Recorder r = Recorder::open(recording);
  const EpisodeRecord e = r.episodes(r.blocks()[0].id, true).at(0);
  ASSERT_GT(e.steps.size(), 20u);
  const StepRecord& s = e.steps[10];
  EXPECT_NEAR(s.command[0], 1.0, 1e-6);  // the pointer is straight right of the window centre
  EXPECT_NEAR(s.command[1], 0.0, 1e-6);
  EXPECT_NEAR(s.action[0], 0.0, 1e-6);  // rotated a quarter turn: straight up
  EXPECT_NEAR(s.action[1], 1.0, 1e-6);
  EXPECT_NEAR(e.final_state[0], 0.5, 1e-6);
  EXPECT_GT(e.final_state[1], 0.95);  // the cursor went up to the wall
  EXPECT_EQ(r.session().status, "aborted");
}

// The geometry xdotool reports for the window whose name matches: {x, y, width, height}.
std::array<int, 4> window_geometry(const BackgroundStudy& app, const std::string& name) {
  const std::string text = app.xdotool_output("search --name '" + name + "' getwindowgeometry");
  std::array<int, 4> g{-1, -1, -1, -1};
  const auto at = text.find("Position: "), size = text.find("Geometry: ");
  if (at == std::string::npos || size == std::string::npos) return g;
  std::sscanf(text.c_str() + at, "Position: %d,%d", &g[0], &g[1]);
  std::sscanf(text.c_str() + size, "Geometry: %dx%d", &g[2], &g[3]);
  return g;
}

TEST(StudyGui, DashboardInAWindowOfItsOwnLeavesTheParticipantsScreenBare) {
  VirtualDisplay display(1920, 1080);
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_dashboard_window");
  const std::string config =
      write_short_config(dir, R"(, "practice_episodes": 1, "episodes_per_block": 2,
    "phase_a_interfaces": 1, "phase_b_interfaces": 1, "n_initial": 1, "estimator_steps": 100)");
  // The participant's last screen and the dashboard's window in the same frame: the scores are on
  // the experimenter's screen alone (the orange phase-B points), as they are over the task with
  // --dashboard.
  const auto participant = dir / "participant.png", dashboard = dir / "dashboard.png";
  const auto r =
      run_mimi("study --drive sim --config " + config + " --data-dir " + (dir / "data").string() +
                   " --dashboard-window --screenshot-screen thanks --after-frames 3"
                   " --screenshot " +
                   participant.string() + " --dashboard-screenshot " + dashboard.string(),
               display.env());
  ASSERT_EQ(r.status, 0) << r.err;
  const cv::Mat thanks = cv::imread(participant.string()), dash = cv::imread(dashboard.string());
  ASSERT_FALSE(thanks.empty());
  ASSERT_FALSE(dash.empty());
  EXPECT_EQ(thanks.cols, 1280);
  EXPECT_EQ(count_color(thanks, 250, 140, 40, 20), 0);
  EXPECT_GT(count_bright(thanks), 3000);  // "Thank you"
  EXPECT_EQ(dash.cols, 640);
  EXPECT_EQ(dash.rows, 900);
  EXPECT_GT(count_color(dash, 250, 140, 40, 20), 20);
  EXPECT_GT(count_bright(dash), 2000);  // its lines and table

  // Asked for without its window, or without the main screenshot: one line, status 2.
  const auto bad =
      run_mimi("study --drive sim --config " + config + " --dashboard-screenshot " +
                   (dir / "d.png").string() + " --screenshot " + (dir / "p.png").string(),
               display.env());
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("--dashboard-screenshot needs --dashboard-window and --screenshot"),
            std::string::npos)
      << bad.err;
}

// A desktop with a second monitor, as a lab has one: --display puts the participant's window
// (fullscreen: that monitor whole) on the display asked for, and the dashboard's window on the
// other one.
TEST(StudyGui, TheParticipantsWindowOpensOnTheDisplayAskedForAndTheDashboardOnTheOther) {
  const auto dir = scratch_dir("gui_two_monitors");
  const VirtualDisplay display = VirtualDisplay::two_monitors(dir);
  REQUIRE_DISPLAY(display);
  const std::string config = write_short_config(dir, R"(, "practice_episodes": 1)");
  const auto run = [&](const std::string& args, const std::filesystem::path& png) {
    return run_mimi("study --drive sim --config " + config + " --data-dir " +
                        (dir / "data").string() +
                        " --dashboard-window --fullscreen --screenshot-screen task"
                        " --after-frames 3 --json --screenshot " +
                        png.string() + " " + args,
                    display.env());
  };
  for (const int asked : {1, 0}) {
    const auto png = dir / ("display" + std::to_string(asked) + ".png");
    const auto r = run(asked == 0 ? "" : "--display " + std::to_string(asked), png);
    ASSERT_EQ(r.status, 0) << r.err;
    const auto report = nlohmann::json::parse(r.out);
    EXPECT_EQ(report.at("display"), asked) << r.out;
    EXPECT_EQ(report.at("dashboard_display"), 1 - asked) << r.out;
    const cv::Mat task = cv::imread(png.string());
    EXPECT_EQ(task.cols, 1024);  // one monitor, not the two of the desktop
    EXPECT_EQ(task.rows, 768);
  }
  // A display the desktop does not have: one line, status 2, nothing recorded.
  const auto before = std::distance(std::filesystem::directory_iterator(dir / "data"), {});
  const auto bad = run("--display 2", dir / "bad.png");
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("there is no display 2: this desktop has 2 (numbered from 0)"),
            std::string::npos)
      << bad.err;
  EXPECT_EQ(std::distance(std::filesystem::directory_iterator(dir / "data"), {}), before);
  EXPECT_FALSE(std::filesystem::exists(dir / "bad.png"));
}

// The replay viewer on the display asked for, of a desktop with two monitors side by side; a
// display the desktop does not have is one line and status 2.
TEST(StudyGui, TheReplayViewerOpensOnTheDisplayAskedFor) {
  const auto dir = scratch_dir("gui_replay_display");
  const VirtualDisplay display = VirtualDisplay::two_monitors(dir);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const std::string recording = (dir / "s.sqlite").string();
  const auto sim = run_mimi("sim --config " + write_short_config(dir) + " --out " + recording);
  ASSERT_EQ(sim.status, 0) << sim.err;
  BackgroundStudy replay(display, dir, recording + " --display 1", "replay");
  std::array<int, 4> g{-1, -1, -1, -1};
  for (int i = 0; i < 100 && g[2] <= 0; ++i) {
    std::this_thread::sleep_for(std::chrono::milliseconds(100));
    g = window_geometry(replay, "MIMI Studio replay");
  }
  EXPECT_GE(g[0], 1024) << replay.output();  // on the right-hand monitor
  EXPECT_LE(g[0] + g[2], 2048) << replay.output();
  EXPECT_TRUE(replay.close());
  const auto bad = run_mimi("replay " + recording + " --display 2", display.env());
  EXPECT_EQ(bad.status, 2) << bad.err;
  EXPECT_NE(bad.err.find("there is no display 2: this desktop has 2"), std::string::npos)
      << bad.err;
}

// Runs xrandr with args on display, quietly; its exit status.
int xrandr(const VirtualDisplay& display, const std::string& args) {
  return std::system((display.env() + "xrandr " + args + " >/dev/null 2>&1").c_str());
}

// A lab's participant monitor unplugged (or switched off) mid-session: the participant no longer
// sees the task, so the session pauses, says why on the dashboard, and holds Resume until the
// monitor is back or the experimenter moves the participant's screen to a lit one; a monitor
// whose mode changes gets the fullscreen window fitted to it; each moment is recorded.
TEST(StudyGui, ASessionPausesWhenTheParticipantsMonitorGoesDark) {
  const auto dir = scratch_dir("gui_monitor_unplugged");
  const VirtualDisplay display = VirtualDisplay::two_monitors(dir);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto data = dir / "data";
  BackgroundStudy app(display, dir,
                      "--drive sim --participant 1 --dashboard-window --fullscreen --display 1 "
                      "--data-dir " +
                          data.string());
  ASSERT_TRUE(app.wait_for_dashboard_window()) << app.output();
  const std::string recording = wait_for_recording(
      data, [](const Recorder& r) { return r.episode_count() >= 1; }, 300);
  ASSERT_FALSE(recording.empty()) << app.output();
  ASSERT_EQ(xrandr(display, "--output DUMMY1 --off"), 0);
  EXPECT_TRUE(app.logs("the participant's window is on no lit monitor")) << app.output();
  const int episodes_then = Recorder::open(recording).episode_count();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_LE(Recorder::open(recording).episode_count(), episodes_then + 1)  // the one under way
      << "episodes went on with no one seeing them";
  ASSERT_EQ(xrandr(display, "--output DUMMY1 --mode 1024x768 --right-of DUMMY0"), 0);
  EXPECT_TRUE(app.logs("the participant's window is on a lit monitor again")) << app.output();
  // Resume, in the dashboard's window (on monitor 1, DUMMY0).
  const std::string dash = "search --name 'experimenter dashboard' mousemove --window %1 ";
  ASSERT_EQ(app.xdotool(dash + "70 30 click 1"), 0);
  EXPECT_TRUE(app.logs("session resumed by the experimenter")) << app.output();
  // The monitor's mode changes: SDL keeps the fullscreen window as it was, part of the task off
  // this 800x600 screen, so the app fits it.
  ASSERT_EQ(xrandr(display, "--addmode DUMMY1 800x600"), 0);
  ASSERT_EQ(xrandr(display, "--output DUMMY1 --mode 800x600"), 0);
  EXPECT_TRUE(app.logs("the participant's monitor is now 800x600 at 1024,0: the screen was fitted"))
      << app.output();
  EXPECT_EQ(window_geometry(app, "^MIMI Studio$"), (std::array<int, 4>{1024, 0, 800, 600}));

  // Dark again, and this time it does not come back: the experimenter moves the participant's
  // screen to the dashboard's monitor (the button under the held Resume's two lines), and the
  // dashboard goes over the task.
  ASSERT_EQ(xrandr(display, "--output DUMMY1 --off"), 0);
  ASSERT_TRUE(app.logs("the participant's window is on no lit monitor", 10, 2)) << app.output();
  ASSERT_EQ(app.xdotool(dash + "300 157 click 1"), 0);
  EXPECT_TRUE(
      app.logs("the participant's screen was moved to the monitor at 0,0 (1024x768), the "
               "dashboard's"))
      << app.output();
  EXPECT_TRUE(app.logs("the participant's window is on a lit monitor again", 10, 2))
      << app.output();
  EXPECT_LT(window_geometry(app, "^MIMI Studio$")[0], 1024) << app.output();
  EXPECT_NE(app.xdotool("search --name 'experimenter dashboard'"), 0) << "its window is open";
  // F3 gives the dashboard its window again, on the lit monitor (SDL still lists the dark one).
  ASSERT_EQ(app.xdotool("key F3"), 0);
  ASSERT_EQ(app.xdotool("search --sync --name 'experimenter dashboard'", 10), 0) << app.output();
  EXPECT_LT(window_geometry(app, "experimenter dashboard")[0], 1024) << app.output();
  EXPECT_TRUE(app.close());

  std::vector<std::string> kinds;
  std::string pause_detail, moved_detail, fitted_detail;
  for (const auto& [kind, detail] : Recorder::open(recording).events()) {
    kinds.push_back(kind);
    if (kind == "pause") pause_detail = detail;
    if (kind == "screen_moved") moved_detail = detail;
    if (kind == "screen_fitted") fitted_detail = detail;
  }
  const std::vector<std::string> expected = {"display_lost",  "display_found", "resume",
                                             "screen_fitted", "display_lost",  "screen_moved",
                                             "display_found"};
  auto at = kinds.begin();
  for (const std::string& kind : expected) {
    at = std::find(at, kinds.end(), kind);
    ASSERT_NE(at, kinds.end()) << "no " << kind << " in its place";
  }
  EXPECT_EQ(pause_detail, "by losing the participant's display");
  EXPECT_EQ(nlohmann::json::parse(moved_detail),
            nlohmann::json({{"monitor", {0, 0, 1024, 768}}, {"dashboard_over_task", true}}));
  EXPECT_EQ(nlohmann::json::parse(fitted_detail),
            nlohmann::json({{"monitor", {1024, 0, 800, 600}}, {"window", {1024, 0, 1024, 768}}}));
}

// The desktop's only monitor going dark pauses the session too (RandR then lists no monitor at
// all, as a headless server always does: the app tells them apart by the monitors it was shown).
TEST(StudyGui, ASessionPausesWhenTheDesktopsOnlyMonitorGoesDark) {
  const auto dir = scratch_dir("gui_only_monitor_dark");
  const VirtualDisplay display = VirtualDisplay::two_monitors(dir);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  ASSERT_EQ(xrandr(display, "--output DUMMY1 --off"), 0);
  const auto data = dir / "data";
  BackgroundStudy app(
      display, dir,
      "--drive sim --participant 1 --dashboard --fullscreen --data-dir " + data.string());
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 100 100")) << app.output();
  const std::string recording = wait_for_recording(
      data, [](const Recorder& r) { return r.episode_count() >= 1; }, 300);
  ASSERT_FALSE(recording.empty()) << app.output();
  ASSERT_EQ(xrandr(display, "--output DUMMY0 --off"), 0);
  EXPECT_TRUE(app.logs("the participant's window is on no lit monitor")) << app.output();
  ASSERT_EQ(xrandr(display, "--output DUMMY0 --mode 1024x768 --pos 0x0"), 0);
  EXPECT_TRUE(app.logs("the participant's window is on a lit monitor again")) << app.output();
  EXPECT_TRUE(app.close());
  std::string lost;
  for (const auto& [kind, detail] : Recorder::open(recording).events())
    if (kind == "display_lost") lost = detail;
  ASSERT_FALSE(lost.empty());
  EXPECT_EQ(nlohmann::json::parse(lost)["monitors"], 0);
}

// The setup screen's "Participant's display", chosen with the pointer, moves the participant's
// window there and the dashboard's window to the other display.
// A participant ID already recorded on the task is not used again by mistake: Start waits until
// the experimenter ticks the box, and "Next unused" picks the ID after the folder's highest.
TEST(StudyGui, TheSetupScreenAsksBeforeAParticipantIdIsUsedAgain) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_participant_again");
  const auto data = dir / "data";
  std::filesystem::create_directories(data);
  const std::string config = write_short_config(dir);
  const std::string earlier = (data / "p3_earlier.sqlite").string();
  {
    SessionRecord s;
    s.task = "cursor";
    s.config = {{"task", "cursor"}};
    s.participant = 3;
    s.phase_order = "BA";
    s.source = {{"kind", "device"}, {"device", "mouse"}};
    Recorder::create(earlier, s).set_status("finished");
  }
  const auto participant_is = [&](int p) {
    return [p, &earlier](const Recorder& r) {
      return r.path() != earlier && r.session().participant == p;
    };
  };
  const std::string args = "--participant 3 --config " + config + " --data-dir " + data.string();
  {
    BackgroundStudy app(display, dir, args);
    // Start, under the warning and its box (1280x800 window), clicked once the app draws at its
    // pace: ImGui's first frames take a quarter of a second each under ASan.
    ASSERT_TRUE(app.wait_for_window("mousemove --window %1 260 667")) << app.output();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ASSERT_EQ(app.click("^MIMI Studio$", 260, 667), 0);
    std::this_thread::sleep_for(std::chrono::milliseconds(1000));
    int recordings = 0;
    for (const auto& f : std::filesystem::directory_iterator(data))
      recordings += f.path().extension() == ".sqlite";
    EXPECT_EQ(recordings, 1) << "Start began a second session of participant 3 unasked";
    ASSERT_EQ(app.click("^MIMI Studio$", 655, 148), 0);  // "Next unused: 4"
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    ASSERT_EQ(app.click("^MIMI Studio$", 260, 572), 0);  // Start, with no warning above it now
    EXPECT_FALSE(wait_for_recording(data, participant_is(4)).empty()) << app.output();
    EXPECT_TRUE(app.close());
  }
  {
    BackgroundStudy app(display, dir, args);
    ASSERT_TRUE(app.wait_for_window("mousemove --window %1 181 236")) << app.output();
    std::this_thread::sleep_for(std::chrono::milliseconds(1500));
    ASSERT_EQ(app.click("^MIMI Studio$", 181, 236),
              0);  // "Record a new session for participant 3 all the same"
    std::this_thread::sleep_for(std::chrono::milliseconds(400));
    ASSERT_EQ(app.click("^MIMI Studio$", 260, 667), 0);
    EXPECT_FALSE(wait_for_recording(data, participant_is(3)).empty()) << app.output();
    EXPECT_TRUE(app.close());
  }
  // Started from the command line, no one is asked: the log says so.
  const auto started = run_mimi(
      "study --drive sim " + args + " --after-frames 2 --screenshot " + (dir / "s.png").string(),
      display.env());
  EXPECT_EQ(started.status, 0) << started.err;
  EXPECT_NE(started.err.find("participant 3 already has 2 cursor session(s)"), std::string::npos)
      << started.err;
}

// Start that cannot make the session (no such camera) says why on the setup screen, where it now
// stays (it was cleared the next frame), and in the log; nothing is recorded.
TEST(StudyGui, TheSetupScreenSaysWhyStartFailedAndRecordsNothing) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_start_fails");
  const auto data = dir / "data";
  std::filesystem::create_directories(data);
  const std::string camera = (dir / "no_such_video.mp4").string();
  BackgroundStudy app(
      display, dir,
      "--task lander --device webcam --camera " + camera + " --data-dir " + data.string());
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 260 652")) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(app.click("^MIMI Studio$", 260, 652), 0);  // Start
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  EXPECT_TRUE(app.running());
  EXPECT_TRUE(app.close());
  EXPECT_NE(app.output().find("the session could not be started: camera '" + camera +
                              "' is neither a camera index nor a video file"),
            std::string::npos)
      << app.output();
  EXPECT_TRUE(std::filesystem::is_empty(data));
}

TEST(StudyGui, TheSetupScreenMovesTheParticipantsWindowToTheDisplayChosen) {
  const auto dir = scratch_dir("gui_two_monitors_setup");
  const VirtualDisplay display = VirtualDisplay::two_monitors(dir);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  BackgroundStudy app(display, dir, "--dashboard-window --data-dir " + (dir / "data").string());
  const std::string dash_name = "experimenter dashboard";
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 600 308")) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  std::array<int, 4> main = window_geometry(app, "^MIMI Studio$");
  std::array<int, 4> side = window_geometry(app, dash_name);
  ASSERT_EQ(main[2], 1024) << app.output();  // as large as a monitor, no larger
  EXPECT_LT(main[0], 1024);                  // on display 0
  EXPECT_GE(side[0], 1024);                  // on display 1
  // The display field's list (the fifth row of the form), then its second entry.
  ASSERT_EQ(app.xdotool("search --name '^MIMI Studio$' mousemove --window %1 600 308 click 1"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(400));
  ASSERT_EQ(app.xdotool("search --name '^MIMI Studio$' mousemove --window %1 600 368 click 1"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(600));
  main = window_geometry(app, "^MIMI Studio$");
  side = window_geometry(app, dash_name);
  EXPECT_GE(main[0], 1024) << app.output();
  EXPECT_LT(side[0], 1024) << app.output();
  EXPECT_TRUE(app.close()) << "the app did not close within 15 s of SIGTERM";
}

TEST(StudyGui, TheDashboardsWindowTakesClicksAndThePointerStaysThePointer) {
  VirtualDisplay display(1920, 1080);
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_dashboard_window_pointer");
  // Two practice episodes through a quarter turn, 300 steps of 4 ms each.
  const std::string config =
      write_short_config(dir, R"(, "practice_episodes": 2, "practice_params": [1.5707963267948966],
    "step_period_ms": 4)");
  const auto data = dir / "data";
  BackgroundStudy app(display, dir,
                      "--start --device mouse --dashboard-window --config " + config +
                          " --data-dir " + data.string());
  const std::string dash_name = "experimenter dashboard";
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 840 400")) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::array<int, 4> main = window_geometry(app, "^MIMI Studio$");
  const std::array<int, 4> side = window_geometry(app, dash_name);
  ASSERT_GT(main[2], 0) << app.output();
  ASSERT_EQ(side[2], 640) << app.output();
  ASSERT_EQ(app.xdotool("key space"), 0);  // the participant's window has the keyboard

  // The first episode with the pointer over the participant's window; the second with it over the
  // dashboard's, out of the participant's window: the command is still the direction from the
  // participant window's centre to the pointer.
  ASSERT_FALSE(wait_for_committed_episode(data, 1).empty()) << app.output();
  const int px = 100, py = 880;  // in the dashboard's window, clear of the participant's
  ASSERT_EQ(app.xdotool("search --name '" + dash_name + "' mousemove --window %1 " +
                        std::to_string(px) + " " + std::to_string(py)),
            0);
  const std::string recording = wait_for_committed_episode(data, 2);
  ASSERT_FALSE(recording.empty()) << app.output();
  // A press at (x, y) in the dashboard's window, released after `held` seconds.
  const auto press_on_dashboard = [&](int x, int y, const std::string& held) {
    return app.xdotool("search --name '" + dash_name + "' mousemove --window %1 " +
                       std::to_string(x) + " " + std::to_string(y) + " mousedown 1 sleep " + held +
                       " mouseup 1");
  };

  // Pause, the first control of the dashboard, clicked in its own window as a person clicks, the
  // button held 150 ms, while the participant's window has the keyboard (the session waits at
  // phase A's instructions; the event is recorded when the session next writes, here its abort).
  // SDL captures the pointer for the window with the keyboard while a button is held: the press
  // must give its window the keyboard, or the button is released over nothing there.
  ASSERT_EQ(press_on_dashboard(70, 30, "0.15"), 0);
  ASSERT_TRUE(app.logs("session paused by the experimenter", 10)) << app.output();
  // A note typed into the dashboard's window once its line is clicked: the click gives the
  // window the keyboard (Enter held, as ImGui misses a key pressed and released in one frame).
  ASSERT_EQ(press_on_dashboard(300, 60, "0.1"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(app.xdotool("type --delay 60 'sneezed'"), 0);
  ASSERT_EQ(app.xdotool("keydown Return sleep 0.15 keyup Return"), 0);
  EXPECT_TRUE(app.logs("note: sneezed", 10)) << app.output();
  // Resume (where Pause was), then Space while the dashboard's window still has the keyboard and
  // no field there takes text: Space is the participant's in either window, and the phase starts.
  ASSERT_EQ(press_on_dashboard(70, 30, "0.15"), 0);
  ASSERT_TRUE(app.logs("session resumed by the experimenter", 10)) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(app.xdotool("key space"), 0);
  ASSERT_FALSE(wait_for_committed_episode(data, 3).empty()) << app.output();
  // F3 moves the dashboard back over the participant's screen, and out again.
  const std::string find_dash = "search --sync --name '" + dash_name + "'";
  ASSERT_EQ(app.xdotool("key F3"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  EXPECT_NE(app.xdotool("search --name '" + dash_name + "'"), 0) << "its window is still open";
  ASSERT_EQ(app.xdotool("key F3"), 0);
  EXPECT_EQ(app.xdotool(find_dash, 10), 0) << "its window did not open again";
  // Abort... (right of Pause) asks first, and the session waits while it asks: a block had run to
  // its end behind the question, steered by the experimenter's pointer. Escape keeps it running.
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  ASSERT_EQ(press_on_dashboard(198, 30, "0.15"), 0);
  EXPECT_TRUE(app.logs("session paused by the abort question", 10)) << app.output();
  ASSERT_EQ(app.xdotool("keydown Escape sleep 0.15 keyup Escape"), 0);
  EXPECT_TRUE(app.logs("session resumed by the abort question", 10)) << app.output();
  EXPECT_TRUE(app.close()) << "the app did not close within 15 s of SIGTERM";
  std::vector<std::pair<std::string, std::string>> events = Recorder::open(recording).events();
  const auto pause = std::find(events.begin(), events.end(),
                               std::pair<std::string, std::string>("pause", "by the experimenter"));
  ASSERT_NE(pause, events.end()) << app.output();
  const auto abort =
      std::find_if(events.begin(), events.end(), [](const auto& e) { return e.first == "abort"; });
  EXPECT_LT(pause, abort);

  const Recorder r = Recorder::open(recording);
  const std::vector<EpisodeRecord> practice = r.episodes(r.blocks()[0].id, true);
  ASSERT_EQ(practice.size(), 2u);
  ASSERT_GT(practice[0].steps.size(), 20u);
  EXPECT_NEAR(practice[0].steps[10].command[0], 1.0, 1e-6);
  EXPECT_NEAR(practice[0].steps[10].command[1], 0.0, 1e-6);
  const Eigen::Vector2d to_pointer((side[0] + px) - (main[0] + main[2] / 2.0),
                                   (main[1] + main[3] / 2.0) - (side[1] + py));
  const Eigen::Vector2d expected = to_pointer.normalized();
  const StepRecord& last = practice[1].steps.back();
  EXPECT_NEAR(last.command[0], expected.x(), 1e-6) << to_pointer.transpose();
  EXPECT_NEAR(last.command[1], expected.y(), 1e-6) << to_pointer.transpose();
}

// The recording in data with at least n notes; empty if none within 10 s.
std::string wait_for_notes(const std::filesystem::path& data, std::size_t n) {
  return wait_for_recording(data, [&](const Recorder& r) { return notes_of(r).size() >= n; });
}

// The experimenter types notes into the dashboard over the participant's instructions: each is in
// the recording at once (before any episode), stamped with where the session was, and its spaces
// and Enter are the note's, not the participant's Start.
TEST(StudyGui, NotesTypedOnTheDashboardAreRecordedAtOnceAndTheirKeysAreTheNotes) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_notes");
  const auto data = dir / "data";
  BackgroundStudy app(display, dir,
                      "--start --device mouse --dashboard --config " + write_short_config(dir) +
                          " --data-dir " + data.string());
  // The note field, under Pause and Abort at the top of the dashboard (1280x800 window), clicked
  // once the app draws at its pace: ImGui shows a new window from its second frame, and the first
  // frames take a quarter of a second each under ASan, so a click at once can find no field.
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 900 121")) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1500));
  ASSERT_EQ(app.xdotool("click 1"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  // Enter held for a while: ImGui 1.86 misses a key pressed and released within one frame.
  const std::string enter = "keydown Return sleep 0.15 keyup Return";
  ASSERT_EQ(app.xdotool("type --delay 40 'sneezed, twice '"), 0);
  ASSERT_EQ(app.xdotool(enter), 0);
  ASSERT_FALSE(wait_for_notes(data, 1).empty()) << app.output();
  ASSERT_EQ(app.xdotool("type --delay 40 'asked a question'"), 0);
  ASSERT_EQ(app.xdotool(enter), 0);
  const std::string recording = wait_for_notes(data, 2);
  ASSERT_FALSE(recording.empty()) << app.output();
  // Out of the field, Space is the participant's again: the practice starts.
  ASSERT_EQ(app.xdotool("search --name '^MIMI Studio$' mousemove --window %1 300 700 click 1"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(200));
  ASSERT_EQ(app.xdotool("keydown space sleep 0.15 keyup space"), 0);
  EXPECT_FALSE(wait_for_committed_episode(data, 1).empty()) << app.output();
  // A note typed while the practice ends and phase A's instructions appear: the new screen
  // takes no keys from the note line (it took them all, and a space started the phase).
  ASSERT_EQ(app.xdotool("search --name '^MIMI Studio$' mousemove --window %1 900 121 click 1"), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  const std::string across = "the practice ended while this was typed";
  ASSERT_EQ(app.xdotool("type --delay 120 '" + across + "'"), 0);
  ASSERT_EQ(app.xdotool(enter), 0);
  EXPECT_FALSE(wait_for_notes(data, 3).empty()) << app.output();
  EXPECT_TRUE(app.close()) << "the app did not close within 15 s of SIGTERM";

  const std::vector<SessionNote> notes = notes_of(Recorder::open(recording));
  ASSERT_EQ(notes.size(), 3u);
  EXPECT_EQ(notes[0].text, "sneezed, twice");
  EXPECT_EQ(notes[1].text, "asked a question");
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(notes[i].where["stage"], "instructions")
        << notes[i].where;  // the spaces did not start it
    EXPECT_EQ(notes[i].where["block"], 1);
    EXPECT_EQ(notes[i].where["episodes_done"], 0);
  }
  EXPECT_EQ(notes[2].text, across);
  EXPECT_EQ(notes[2].where["stage"], "instructions") << notes[2].where;  // phase A's, not begun
  EXPECT_EQ(notes[2].where["episodes_done"], 2);
  const Recorder r = Recorder::open(recording);
  EXPECT_LT(notes[1].time, r.episodes(r.blocks()[0].id, false).at(0).started_at);
  EXPECT_EQ(r.episode_count(), 2);
}

TEST(StudyGui, UdpStreamSteersTheCursorAndIsRecorded) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_udp");
  const std::string config = write_quarter_turn_practice_config(dir);
  const auto data = dir / "data";
  const int port = LoopbackUdpSocket().port();  // free a moment ago: the app takes it
  const LoopbackUdpSocket state_receiver;       // the session streamed out to another program
  std::vector<std::string> state_datagrams;     // read as they come: a socket's buffer is small
  std::jthread state_reader([&](std::stop_token closed) {  // joined on a failed ASSERT too
    while (!closed.stop_requested())
      if (std::optional<std::string> d = state_receiver.receive(100))
        state_datagrams.push_back(std::move(*d));
  });
  BackgroundStudy app(display, dir,
                      "--start --device udp --udp-port " + std::to_string(port) +
                          " --udp-from 127.0.0.1 --udp-state-to " + state_receiver.address() +
                          " --config " + config + " --data-dir " + data.string());
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 640 400")) << app.output();
  app.logs("listening for commands", 5);
  // Another program streams "right" every 2 ms, after one datagram that is not a command; a third,
  // on another address (another machine on the lab's network), streams "left", to be ignored.
  const LoopbackUdpSocket stranger_socket(port, "127.0.0.2");
  const std::string stranger = stranger_socket.address();
  std::jthread sender([&](std::stop_token stop) {
    LoopbackUdpSocket(port).send("left\n");
    while (!stop.stop_requested()) {
      LoopbackUdpSocket(port).send("1 0");  // a socket per datagram, as a shell's /dev/udp
      stranger_socket.send("-1 0");
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
    }
  });
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  ASSERT_EQ(app.xdotool("key space"), 0);
  const std::string recording = wait_for_committed_episode(data);
  sender.request_stop();
  sender.join();
  // Then two programs stream at once, each from its own socket: their commands interleave.
  {
    const LoopbackUdpSocket a(port), b(port);
    for (int i = 0; i < 20; ++i) {
      (i % 2 ? a : b).send("1 0");
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
  }
  std::this_thread::sleep_for(std::chrono::milliseconds(300));
  EXPECT_TRUE(app.close()) << "the app did not close within 15 s of SIGTERM";
  state_reader.request_stop();
  state_reader.join();
  ASSERT_FALSE(recording.empty()) << app.output();
  const Recorder r = Recorder::open(recording);
  EXPECT_EQ(r.session().source["device"], "udp");
  EXPECT_EQ(r.session().source["udp_port"], port);
  EXPECT_EQ(r.session().source["udp_from"], "127.0.0.1");
  const EpisodeRecord e = r.episodes(r.blocks()[0].id, true).at(0);
  ASSERT_GT(e.steps.size(), 20u);
  long last_datagram = 0;
  for (const StepRecord& s : e.steps) {
    EXPECT_NEAR(s.command[0], 1.0, 1e-12);
    EXPECT_NEAR(s.command[1], 0.0, 1e-12);
    EXPECT_NEAR(s.action[1], 1.0, 1e-9);  // rotated a quarter turn: straight up
    const long datagram = s.device.at("datagram").get<long>();
    EXPECT_GE(datagram, last_datagram);  // the newest command each step, never an older one
    last_datagram = datagram;
    const double age = s.wall_time - s.device.at("received_at").get<double>();
    EXPECT_GT(age, -0.01);  // one clock; the step reads just after its wall_time
    EXPECT_LT(age, 1.0);    // sent every 2 ms
  }
  EXPECT_GT(last_datagram, 1);
  EXPECT_GT(e.final_state[1], 0.95);
  const auto events = r.events();
  EXPECT_NE(std::find(events.begin(), events.end(),
                      std::pair<std::string, std::string>(
                          "stream_ignored",
                          R"({"problem":"'left' is not 2 decimal numbers of at most 1e6"})")),
            events.end());
  EXPECT_NE(std::find(events.begin(), events.end(),
                      std::pair<std::string, std::string>(
                          "stream_foreign", nlohmann::json({{"sender", stranger}}).dump())),
            events.end());
  // A socket per datagram (the sender above) is not two programs; the two at the end are.
  EXPECT_EQ(std::count_if(events.begin(), events.end(),
                          [](const auto& e) { return e.first == "stream_interleaved"; }),
            1);
  EXPECT_NE(app.output().find("two programs are sending commands at once"), std::string::npos);
  EXPECT_NE(app.output().find("listening for commands (2 numbers a datagram) on UDP 127.0.0.1:" +
                              std::to_string(port) + ", from 127.0.0.1 alone"),
            std::string::npos)
      << app.output();

  // What the session streamed out: its stages, and the first episode's steps as recorded.
  EXPECT_NE(
      std::find(events.begin(), events.end(),
                std::pair<std::string, std::string>(
                    "state_stream", nlohmann::json({{"to", state_receiver.address()}}).dump())),
      events.end());
  std::vector<nlohmann::json> first_episode;
  bool saw_stage = false;
  for (const std::string& datagram : state_datagrams) {
    const nlohmann::json m = nlohmann::json::parse(datagram);
    saw_stage |= m["kind"] == "stage" && m["stage"] == "episode" && m["phase"] == "practice";
    if (m["kind"] == "step" && m["episode"] == 1) first_episode.push_back(m);
  }
  EXPECT_TRUE(saw_stage);
  ASSERT_EQ(first_episode.size(), e.steps.size());
  for (std::size_t i = 0; i < e.steps.size(); ++i) {
    EXPECT_EQ(first_episode[i]["t"], e.steps[i].t);
    EXPECT_EQ(first_episode[i]["command"], nlohmann::json({1.0, 0.0}));
    EXPECT_EQ(first_episode[i]["state"].get<std::vector<double>>(),
              std::vector<double>(e.steps[i].state.data(), e.steps[i].state.data() + 2));
  }
  EXPECT_EQ(first_episode.back()["done"], true);
}

TEST(StudyGui, AUdpPortInUseIsOneLineAndStatusTwoAndRecordsNothing) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_udp_busy");
  const LoopbackUdpSocket busy;  // another program has the port
  ASSERT_GT(busy.port(), 0);
  const std::string port = std::to_string(busy.port());
  const auto r = run_mimi("study --start --device udp --udp-port " + port + " --data-dir " +
                              (dir / "data").string() + " --config " + write_short_config(dir),
                          display.env());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(
      r.err.find("cannot listen for commands on 127.0.0.1:" + port + ": Address already in use"),
      std::string::npos)
      << r.err;
  std::error_code ec;
  EXPECT_TRUE(std::filesystem::is_empty(dir / "data", ec)) << "a recording was left behind";
}

TEST(StudyGui, WebcamHandDrivesTheLanderAndIsRecorded) {
  SKIP_WITHOUT_HAND_DATA();
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_webcam");
  // The camera is a video of the test photo's hand moving (10 s at 30 FPS); quick lander steps.
  const auto video = dir / "hand.avi";
  ASSERT_TRUE(vision::testing::write_synthetic_video(video, 300));
  std::ofstream(dir / "lander.json")
      << R"({"task": "lander", "practice_episodes": 1, "episodes_per_block": 1,
    "phase_a_interfaces": 1, "phase_b_interfaces": 1, "n_initial": 1, "estimator_steps": 50,
    "estimator_seeds": 1, "step_period_ms": 4, "between_block_seconds": 0.2})";
  const auto data = dir / "data";
  BackgroundStudy app(display, dir,
                      "--start --device webcam --save-camera-video --camera " + video.string() +
                          " --config " + (dir / "lander.json").string() + " --data-dir " +
                          data.string());
  ASSERT_TRUE(app.wait_for_window("windowfocus --sync %1")) << app.output();
  ASSERT_TRUE(calibrate_and_start(app, std::chrono::milliseconds(1500)))
      << app.output();  // while the hand moves
  const std::string recording = wait_for_committed_episode(data);
  // Killed, so the camera's video is never finished either: what was recorded must still read.
  app.kill();
  ASSERT_FALSE(recording.empty()) << app.output();

  const Recorder r = Recorder::open(recording);
  EXPECT_EQ(r.session().source["device"], "webcam");
  EXPECT_EQ(r.session().source["camera"], video.string());
  const EpisodeRecord e = r.episodes(r.blocks().at(0).id, true).at(0);
  ASSERT_GT(e.steps.size(), 10u);
  int with_hand = 0;
  double largest = 0;
  for (const StepRecord& s : e.steps) {
    ASSERT_TRUE(s.device.is_object()) << "step " << s.t;
    if (s.device["hand"].get<bool>()) {
      ++with_hand;
      EXPECT_EQ(s.device["landmarks"].size(), 63u);
      EXPECT_EQ(s.device["distances"].size(), 4u);
    }
    EXPECT_LE(s.command.cwiseAbs().maxCoeff(), 1.0);
    largest = std::max(largest, s.command.cwiseAbs().maxCoeff());
  }
  EXPECT_GT(with_hand, static_cast<int>(e.steps.size()) * 9 / 10);  // the hand is in every frame
  EXPECT_GT(largest, 0.05);  // the moving hand moves the command
  // The camera's frames were kept, and each step names its frame there. A killed app's video has
  // no index (it is written on closing), so its frames are counted by reading them.
  EXPECT_EQ(e.steps.back().device["video_file"],
            std::filesystem::path(recording).filename().string() + ".camera-1.avi");
  cv::VideoCapture kept(recording + ".camera-1.avi");
  ASSERT_TRUE(kept.isOpened());
  long kept_frames = 0;
  for (cv::Mat frame; kept.read(frame) && !frame.empty();) ++kept_frames;
  const long last_frame = e.steps.back().device["video_frame"].get<long>();
  EXPECT_GE(last_frame, 0);
  EXPECT_LT(last_frame, kept_frames);
  // The calibrated range is in the episode's source state and in the events.
  EXPECT_TRUE(e.source_state.contains("normaliser")) << e.source_state.dump();
  bool calibrated = false;
  for (const auto& [kind, detail] : r.events()) calibrated |= kind == "calibration";
  EXPECT_TRUE(calibrated);

  // The replay viewer shows each step's kept camera frame right of the task, with the hand the
  // tracker found there drawn over it (green bones); without the video, it says so in amber.
  const auto camera_part = [](const cv::Mat& shot) {
    return shot(cv::Rect(shot.cols * 7 / 10, 60, shot.cols * 3 / 10, shot.rows / 2));
  };
  const std::string replay = "replay " + recording + " --frame 20 --after-frames 5";
  const cv::Mat with_video = screenshot(display, replay, dir / "replay.png");
  ASSERT_FALSE(with_video.empty());
  EXPECT_GT(count_color(camera_part(with_video), 80, 220, 80, 40), 100) << "no hand drawn";
  // The video export puts them beside the task too, one on every frame.
  const auto exported = [&] {
    const auto x = run_mimi("replay " + recording + " --export-video " +
                            (dir / "replay.mp4").string() + " --force --json");
    EXPECT_EQ(x.status, 0) << x.err;
    return x.status == 0 ? nlohmann::json::parse(x.out) : nlohmann::json();
  };
  const nlohmann::json with_camera = exported();
  EXPECT_GT(with_camera.value("frames", 0), 10);
  EXPECT_EQ(with_camera["camera_frames"], with_camera["frames"]);
  cv::VideoCapture mp4((dir / "replay.mp4").string());
  ASSERT_TRUE(mp4.set(cv::CAP_PROP_POS_FRAMES, 20));
  cv::Mat export_frame;
  ASSERT_TRUE(mp4.read(export_frame));
  EXPECT_GT(count_color(camera_part(export_frame), 80, 220, 80, 40), 100) << "none exported";

  std::filesystem::rename(recording + ".camera-1.avi", dir / "moved.avi");
  const cv::Mat without = screenshot(display, replay, dir / "replay_without.png");
  ASSERT_FALSE(without.empty());
  EXPECT_LT(count_color(camera_part(without), 80, 220, 80, 40), 10);
  EXPECT_GT(count_color(camera_part(without), 240, 180, 40, 30), 100) << "no word of the video";
  // Exported all the same, saying why in its place and in the report.
  const nlohmann::json without_camera = exported();
  EXPECT_EQ(without_camera["camera_frames"], 0);
  ASSERT_EQ(without_camera["camera_problems"].size(), 1u) << without_camera.dump();
  EXPECT_NE(without_camera["camera_problems"][0].get<std::string>().find(
                recording + ".camera-1.avi is not there"),
            std::string::npos)
      << without_camera.dump();
  EXPECT_TRUE(with_camera["camera_problems"].empty());
}

TEST(StudyGui, CameraThatStopsPausesTheSessionAndIsRecorded) {
  SKIP_WITHOUT_HAND_DATA();
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_camera_stops");
  // A camera that stops after 12 s: after the calibration has ended, even on a loaded machine
  // where the first hand is tracked seconds after the start, and during the practice, its
  // between-block screen or the next phase's instructions, each of which shows the Paused screen.
  // An episode that ends before the camera stops is rightly kept, and the times tell them apart.
  const auto video = dir / "short.avi";
  ASSERT_TRUE(vision::testing::write_synthetic_video(video, 360));
  std::ofstream(dir / "lander.json")
      << R"({"task": "lander", "practice_episodes": 2, "episodes_per_block": 1,
    "phase_a_interfaces": 1, "phase_b_interfaces": 1, "n_initial": 1, "estimator_steps": 50, "estimator_seeds": 1})";
  const auto data = dir / "data";
  const auto paused_png = dir / "paused.png", dashboard_png = dir / "dashboard.png";
  BackgroundStudy app(
      display, dir,
      "--start --device webcam --save-camera-video --camera " + video.string() + " --config " +
          (dir / "lander.json").string() + " --data-dir " + data.string() +
          " --dashboard-window --screenshot-screen paused --after-frames 3 "
          "--screenshot " +
          paused_png.string() + " --dashboard-screenshot " + dashboard_png.string());
  ASSERT_TRUE(app.wait_for_window("windowfocus --sync %1")) << app.output();
  ASSERT_TRUE(calibrate_and_start(app, std::chrono::milliseconds(500))) << app.output();
  // The app ends by itself once it has taken the Paused screen's picture.
  EXPECT_TRUE(app.exits(30)) << "no paused screen within 30 s: " << app.output();
  EXPECT_TRUE(app.close()) << "the app did not close within 15 s of SIGTERM";
  EXPECT_GT(count_bright(cv::imread(paused_png.string())), 500) << "no paused screen";
  // The dashboard holds Resume back until the camera is restarted, and says why in amber under
  // the note line.
  const cv::Mat dashboard = cv::imread(dashboard_png.string());
  ASSERT_FALSE(dashboard.empty());
  EXPECT_GT(count_color(dashboard(cv::Rect(0, 90, dashboard.cols, 40)), 240, 180, 40, 40), 200);

  std::string recording;
  for (const auto& f : std::filesystem::directory_iterator(data))
    if (f.path().extension() == ".sqlite") recording = f.path().string();
  ASSERT_FALSE(recording.empty()) << app.output();
  const Recorder r = Recorder::open(recording);
  EXPECT_EQ(r.session().status, "aborted");
  const std::vector<EventRecord> events = r.event_records();
  const auto at = [&](const std::string& kind) {
    return std::find_if(events.begin(), events.end(),
                        [&](const EventRecord& e) { return e.kind == kind; });
  };
  ASSERT_NE(at("camera_failed"), events.end()) << app.output();
  ASSERT_NE(at("pause"), events.end());
  EXPECT_LT(at("camera_failed"), at("pause"));  // the failure paused the session
  EXPECT_EQ(at("pause")->detail, "by the camera");
  // The episode in progress when the camera stopped never finished, so nothing half-made was
  // kept: every committed episode ended before the failure.
  const std::string failed = at("camera_failed")->time;
  for (const BlockRecord& b : r.blocks())
    for (const EpisodeRecord& e : r.episodes(b.id, false))
      EXPECT_LE(e.ended_at, failed) << "block " << b.id << " episode " << e.index;
  // The app ended by itself, so the kept video was finished: its index counts its frames.
  cv::VideoCapture kept(recording + ".camera-1.avi");
  ASSERT_TRUE(kept.isOpened());
  EXPECT_GT(kept.get(cv::CAP_PROP_FRAME_COUNT), 30);
}

// The participant's window closed by hand (its close button, as a window manager sends it) while
// a session runs asks first, the session paused meanwhile: Keep running resumes it, and Stop
// closes the app with the session aborted and its episodes kept.
TEST(StudyGui, ClosingTheParticipantsWindowDuringASessionAsksFirst) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  REQUIRE_XDOTOOL();
  const auto dir = scratch_dir("gui_close_asks");
  const auto data = dir / "data";
  BackgroundStudy app(display, dir,
                      phase_a_with_a_person(dir, data, R"(, "phase_a_interfaces": 2)"));
  ASSERT_TRUE(app.wait_for_window("mousemove --window %1 840 400")) << app.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  const std::string id = app.xdotool_output("search --name '^MIMI Studio$'");
  // Where the question's buttons are in the 1280x800 window.
  constexpr int kStopX = 485, kKeepX = 705, kButtonsY = 458;
  ASSERT_TRUE(testing::request_window_close(display.name(), id)) << id;
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ASSERT_TRUE(app.running()) << "the window closed without asking: " << app.output();
  ASSERT_EQ(app.click("^MIMI Studio$", kKeepX, kButtonsY), 0);
  std::this_thread::sleep_for(std::chrono::milliseconds(500));
  // Kept running: the phase starts, and its first block's episode is recorded.
  ASSERT_EQ(app.xdotool("key space"), 0);
  const std::string recording = wait_for_committed_episode(data);
  ASSERT_FALSE(recording.empty()) << app.output();
  ASSERT_TRUE(app.running());
  ASSERT_TRUE(testing::request_window_close(display.name(), id));
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ASSERT_TRUE(app.running());
  ASSERT_EQ(app.click("^MIMI Studio$", kStopX, kButtonsY), 0);
  EXPECT_TRUE(app.exits()) << app.output();
  const Recorder r = Recorder::open(recording);
  EXPECT_EQ(r.session().status, "aborted");
  EXPECT_GE(r.episode_count(), 1);
  // The session waited while each question showed.
  std::vector<std::string> pauses;
  for (const auto& [kind, detail] : r.events())
    if (kind == "pause" || kind == "resume") pauses.push_back(kind + " " + detail);
  EXPECT_EQ(pauses,
            (std::vector<std::string>{"pause by the close question", "resume by the close question",
                                      "pause by the close question"}));

  // With no session running (the setup screen) there is nothing to ask.
  BackgroundStudy setup(display, dir, "--data-dir " + data.string());
  ASSERT_TRUE(setup.wait_for_window("mousemove --window %1 10 10")) << setup.output();
  std::this_thread::sleep_for(std::chrono::milliseconds(1000));
  ASSERT_TRUE(testing::request_window_close(display.name(),
                                            setup.xdotool_output("search --name '^MIMI Studio$'")));
  EXPECT_TRUE(setup.exits()) << setup.output();
}

TEST(StudyGui, StoppedSessionIsListedAndResumesToTheEnd) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_resume");
  const std::string config = write_short_config(dir);
  const auto data = dir / "data";
  // Leaving at the first between-block screen aborts the session after its first scored block.
  const auto first = run_mimi("study --drive sim --config " + config + " --data-dir " +
                                  data.string() + " --screenshot " + (dir / "b.png").string() +
                                  " --screenshot-screen between_blocks --after-frames 2 --json",
                              display.env());
  ASSERT_EQ(first.status, 0) << first.err;
  const auto stopped = nlohmann::json::parse(first.out);
  EXPECT_EQ(stopped["status"], "aborted");
  const std::string recording = stopped["recording"];

  const auto unfinished = scan_study_folder(data.string()).sessions;
  ASSERT_EQ(unfinished.size(), 1u);
  EXPECT_EQ(unfinished[0].path, recording);
  EXPECT_EQ(unfinished[0].task, "cursor");
  EXPECT_EQ(unfinished[0].state, "aborted");
  EXPECT_EQ(unfinished[0].summary.episodes, stopped["episodes"].get<int>());

  const auto resumed =
      run_mimi("study --resume " + recording + " --exit-when-done --json", display.env());
  ASSERT_EQ(resumed.status, 0) << resumed.err;
  const auto done = nlohmann::json::parse(resumed.out);
  EXPECT_EQ(done["status"], "finished");
  EXPECT_EQ(done["episodes"], 2 + 2 * 3 + 3 * 3);
  const auto after = scan_study_folder(data.string()).sessions;
  ASSERT_EQ(after.size(), 1u);
  EXPECT_FALSE(after[0].unfinished());
}

TEST(StudyGui, BadOptionsAreOneLineAndStatusTwo) {
  const auto dir = scratch_dir("gui_bad");
  std::ofstream(dir / "cursor.json") << R"({"practice_episodes": 1})";
  for (const std::string& args :
       {std::string("study --config ") + (dir / "missing.json").string(),
        std::string("study --device keyboard"),
        std::string("study --resume ") + (dir / "missing.sqlite").string(),
        std::string("study --after-frames 0"), std::string("study --device udp --udp-port 0"),
        std::string("study --task lander --device udp --udp-port 70000"),
        std::string("study --device udp --udp-from lab-pc"),
        std::string("study --udp-state-to 127.0.0.1"), std::string("study --text-scale 4"),
        std::string("study --text-scale 0.2"), std::string("study --after-frames 5"),
        // An empty value took the next argument as its own: a data folder named --json.
        std::string("study --data-dir= --json"),
        // A resume keeps the recording's settings: one that would set them is refused.
        std::string("study --resume x.sqlite --config c.json"),
        std::string("study --resume x.sqlite --participant 3"),
        std::string("study --config ") + (dir / "cursor.json").string() + " --task lander",
        std::string("study --start --screenshot ") + dir.string(),
        std::string("study --start --screenshot ") + (dir / "shot").string(),
        // Another device's flags were ignored.
        std::string("study --device mouse --camera 1"),
        std::string("study --start --udp-port 9000"),
        std::string("study --device udp --user novice"),
        std::string("study --drive sim --save-camera-video"),
        // The form holds 64-bit seeds; a larger one had wrapped around.
        std::string("study --seed 18446744073709551615"),
        std::string("replay ") + (dir / "missing.sqlite").string()}) {
    const auto r = run_mimi(args, "DISPLAY= ");
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::count_lines(r.err), 1) << args << ": " << r.err;
  }
  // Without a display the app says so, in one line.
  const auto r = run_mimi("study --data-dir " + (dir / "data").string(), "DISPLAY= ");
  EXPECT_EQ(r.status, 2);
  EXPECT_NE(r.err.find("no display"), std::string::npos) << r.err;
  EXPECT_EQ(testing::count_lines(r.err), 1) << r.err;
}

// The report counts the frames drawn, not the intervals between them (it said 6 for 7).
TEST(StudyGui, TheReportCountsEveryFrameDrawn) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_frame_count");
  const auto r = run_mimi("study --data-dir " + (dir / "data").string() + " --screenshot " +
                              (dir / "setup.png").string() + " --after-frames 7 --json",
                          display.env());
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_EQ(nlohmann::json::parse(r.out)["frames"]["frames"], 7) << r.out;
}

// Refused before a session is recorded: a screenshot the app could not write (it ran the practice
// first, then left an aborted recording) and a camera that is not there or a file that is not a
// video (each recorded a session that the camera then paused).
TEST(StudyGui, AScreenshotOrCameraThatCannotWorkIsRefusedBeforeAnythingIsRecorded) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_refused_first");
  const std::string cursor = write_short_config(dir), lander = (dir / "lander.json").string();
  std::ofstream(lander) << R"({"task": "lander", "practice_episodes": 1})";
  const auto data = dir / "data";
  struct Case {
    std::string args, mentions;
  };
  for (const Case& c :
       {Case{"--config " + cursor + " --drive sim --screenshot " +
                 (dir / "typo" / "shot.png").string(),
             "no folder"},
        Case{"--config " + lander + " --device webcam --camera 63", "there is no /dev/video63"},
        // A file that is not a video had started a session that the camera at once paused.
        Case{"--config " + lander + " --device webcam --camera " + lander,
             "not a video OpenCV can read a frame from"}}) {
    const auto r =
        run_mimi("study --start --data-dir " + data.string() + " " + c.args, display.env());
    EXPECT_EQ(r.status, 2) << c.args << ": " << r.err;
    // The window's info line waits until the app has started: the error is all there is.
    EXPECT_EQ(testing::count_lines(r.err), 1) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find("mimi study: error: "), std::string::npos) << c.args << ": " << r.err;
    EXPECT_NE(r.err.find(c.mentions), std::string::npos) << c.args << ": " << r.err;
  }
  EXPECT_TRUE(!std::filesystem::exists(data) || std::filesystem::is_empty(data));
}

TEST(StudyGui, AFullDiskStopsTheSessionOnScreenAndTheAppEndsWithStatusOne) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = testing::small_disk_scratch_dir("gui_disk_full");
  const std::string config = write_short_config(dir);
  const testing::SmallDisk disk(dir / "small", "120k");  // room for the first episode only
  if (!disk.mounted) GTEST_SKIP() << "cannot mount a small tmpfs here (it needs root)";
  const auto r = run_mimi("study --drive sim --config " + config + " --data-dir " +
                              disk.dir.string() + " --exit-when-done --json",
                          display.env());
  EXPECT_EQ(r.status, 1) << r.err;
  EXPECT_NE(r.err.find("MB free for " + disk.dir.string()), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("disk nearly full: "), std::string::npos) << r.err;  // dashboard
  EXPECT_NE(r.err.find("the session stopped: cannot write"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("database or disk is full"), std::string::npos) << r.err;
  const auto report = nlohmann::json::parse(r.out);  // the report still comes, on one line
  EXPECT_EQ(report["status"], "interrupted");        // stopped mid-way: resumable
  EXPECT_GE(report["episodes"].get<int>(), 1);
  EXPECT_EQ(Recorder::open(report["recording"].get<std::string>()).episode_count(),
            report["episodes"].get<int>());
}

TEST(StudyGui, ADataFolderThatIsAFileIsOneLineAndStatusTwo) {
  VirtualDisplay display;
  REQUIRE_DISPLAY(display);
  const auto dir = scratch_dir("gui_data_file");
  std::ofstream(dir / "a_file") << "x";
  const auto r =
      run_mimi("study --drive sim --data-dir " + (dir / "a_file").string(), display.env());
  EXPECT_EQ(r.status, 2) << r.err;
  EXPECT_NE(r.err.find("a_file: not a folder"), std::string::npos) << r.err;
  EXPECT_EQ(testing::read_text(dir / "a_file"), "x");
  // Only the last part is made: a mistyped path must not grow a tree of folders.
  const auto typo =
      run_mimi("study --drive sim --data-dir " + (dir / "typo" / "data").string(), display.env());
  EXPECT_EQ(typo.status, 2) << typo.err;
  EXPECT_NE(typo.err.find("no folder " + (dir / "typo").string() + " to make it in"),
            std::string::npos)
      << typo.err;
  EXPECT_EQ(testing::count_lines(typo.err), 1) << typo.err;
  EXPECT_FALSE(std::filesystem::exists(dir / "typo"));
  // A name longer than the file system takes: its reason, in the one line.
  const auto too_long = run_mimi(
      "study --drive sim --data-dir " + (dir / std::string(300, 'x')).string(), display.env());
  EXPECT_EQ(too_long.status, 2) << too_long.err;
  EXPECT_NE(too_long.err.find("cannot make the folder: File name too long"), std::string::npos)
      << too_long.err;
  EXPECT_EQ(testing::count_lines(too_long.err), 1) << too_long.err;
}

}  // namespace
}  // namespace mimi
