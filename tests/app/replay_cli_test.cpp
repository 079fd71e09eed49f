// mimi replay --export-video, and the re-simulation behind the replay viewer.
#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <opencv2/videoio.hpp>

#include "app/cli_util.h"
#include "app/episode_replay.h"
#include "support/recording_damage.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

using testing::run_mimi;
using testing::scratch_dir;

std::string short_recording(const std::filesystem::path& dir, const std::string& task = "cursor",
                            const std::string& more_config = "") {
  const auto config = dir / "short.json";
  std::ofstream(config)
      << R"({"task": ")" << task
      << R"(", "practice_episodes": 1, "episodes_per_block": 2, "phase_a_interfaces": 1,
    "phase_b_interfaces": 1, "n_initial": 1, "estimator_steps": 50, "estimator_seeds": 1)"
      << more_config << "}";
  const std::string out = (dir / "s.sqlite").string();
  const auto r = run_mimi("sim --config " + config.string() + " --seed 4 --out " + out);
  EXPECT_EQ(r.status, 0) << r.err;
  return out;
}

TEST(EpisodeReplay, ResimulationReproducesTheRecordedStates) {
  for (const std::string task : {"cursor", "lander"}) {
    const auto dir = scratch_dir("replay_resim_" + task);
    const ReplayIndex index = load_replay_index(short_recording(dir, task));
    ASSERT_EQ(index.items.size(), 1u + 2 + 2);
    const Recorder recorder = Recorder::open((dir / "s.sqlite").string());
    for (const ReplayItem& item : index.items) {
      const EpisodeRecord e = recorder.episodes(item.block.id, true).at(item.episode.index);
      const ReplayFrames frames = replay_episode(task, e);
      EXPECT_EQ(frames.diverged_at, -1) << task << " episode " << item.number;
      EXPECT_EQ(frames.scenes.size(), e.steps.size() + 1);
    }
  }
}

TEST(EpisodeReplay, EpisodeListsAreParsedOrRefused) {
  EXPECT_EQ(parse_episode_list("1,4,7-9", 10), (std::vector<int>{1, 4, 7, 8, 9}));
  EXPECT_EQ(parse_episode_list("3,1-2", 10), (std::vector<int>{3, 1, 2}));  // in the order asked
  for (const std::string bad : {"0", "11", "3-1", "a", "2x", "", "1,,2", "2,1,1", "1-3,2"})
    EXPECT_THROW(parse_episode_list(bad, 10), UsageError) << bad;
}

TEST(EpisodeReplay, NotesPointAtTheEpisodeTheyWereWrittenIn) {
  const auto dir = scratch_dir("replay_notes");
  const std::string rec = short_recording(dir);
  ASSERT_EQ(run_mimi("note " + rec + " 'debrief'").status, 0);
  {
    Recorder r = Recorder::open(rec);
    r.add_event(kNoteEvent, note_detail({utc_now(), "sneezed", {{"episodes_done", 2}}}));
  }
  const ReplayIndex index = load_replay_index(rec);
  ASSERT_EQ(index.notes.size(), 2u);
  EXPECT_EQ(index.notes[0].text, "debrief");
  const int n = static_cast<int>(index.items.size());
  EXPECT_EQ(episode_of_note(index.notes[0], n), n);  // after the session: the last episode
  EXPECT_EQ(episode_of_note(index.notes[1], n), 3);  // during the third
  EXPECT_EQ(episode_of_note({"", "x", {{"episodes_done", 0}}}, n), 1);
  EXPECT_EQ(episode_of_note({"", "x", {{"episodes_done", 99}}}, n), n);
  EXPECT_EQ(episode_of_note({"", "x", nlohmann::json::object()}, n), n);
}

// The --json report of `mimi replay recording --export-video dir/v.mp4 --episodes episodes`
// (null if it failed, with the reason as a test failure) and what stderr said.
std::pair<nlohmann::json, std::string> export_video(const std::string& recording,
                                                    const std::filesystem::path& dir,
                                                    const std::string& episodes) {
  const auto r = run_mimi("replay " + recording + " --export-video " + (dir / "v.mp4").string() +
                          " --episodes " + episodes + " --json");
  EXPECT_EQ(r.status, 0) << r.err;
  EXPECT_TRUE(testing::partial_files(dir).empty());
  return {r.status == 0 ? nlohmann::json::parse(r.out) : nlohmann::json(), r.err};
}

// The frames of dir/v.mp4 (-1 if it does not open) and their size, "960x720".
std::pair<int, std::string> video_frames(const std::filesystem::path& dir) {
  cv::VideoCapture capture((dir / "v.mp4").string());
  if (!capture.isOpened()) return {-1, ""};
  return {static_cast<int>(capture.get(cv::CAP_PROP_FRAME_COUNT)),
          std::to_string(static_cast<int>(capture.get(cv::CAP_PROP_FRAME_WIDTH))) + "x" +
              std::to_string(static_cast<int>(capture.get(cv::CAP_PROP_FRAME_HEIGHT)))};
}

TEST(ReplayCli, ExportsTheChosenEpisodesAsAVideo) {
  const auto dir = scratch_dir("replay_video");
  const std::string recording = short_recording(dir);
  const auto [report, err] = export_video(recording, dir, "2-3");
  ASSERT_FALSE(report.is_null());
  EXPECT_EQ(report["episodes"], 2);
  EXPECT_TRUE(report["damaged_episodes"].empty());
  EXPECT_TRUE(report["departed_episodes"].empty());
  const ReplayIndex index = load_replay_index(recording);
  const int expected = index.items[1].episode.length + 1 + index.items[2].episode.length + 1;
  EXPECT_EQ(report["frames"], expected);
  // The size asked for (the default), the caption inside it (it was 56 pixels taller).
  EXPECT_EQ(video_frames(dir), std::pair(expected, std::string("960x720")));
}

// MPEG-4 takes a frame rate of at most 5 digits after OpenCV writes it to 0.001: a step of 9 ms
// (111.111 fps) could not be written at all. It is written to 0.01 instead.
TEST(ReplayCli, AStepRateOfManyDecimalsIsWrittenAtTheNearestRateMpeg4Takes) {
  const auto dir = scratch_dir("replay_video_rate");
  const std::string recording = short_recording(dir, "cursor", R"(, "step_period_ms": 9)");
  const auto [report, err] = export_video(recording, dir, "1");
  ASSERT_FALSE(report.is_null()) << err;
  EXPECT_DOUBLE_EQ(report["fps"].get<double>(), 111.11);
  EXPECT_EQ(testing::count_lines(err), 0) << err;  // no FFmpeg or OpenCV lines
  cv::VideoCapture capture((dir / "v.mp4").string());
  EXPECT_NEAR(capture.get(cv::CAP_PROP_FPS), 111.11, 0.01);
  EXPECT_EQ(video_frames(dir).first, report["frames"].get<int>());
}

// The export writes beside the video under a name of its own: a file the user keeps under the
// name an earlier version wrote to stays as it is.
TEST(ReplayCli, AFileWithATemporaryLookingNameIsLeftAlone) {
  const auto dir = scratch_dir("replay_video_partial_name");
  const std::string recording = short_recording(dir);
  std::ofstream(dir / "v.partial.mp4") << "mine";
  const auto [report, err] = export_video(recording, dir, "1");
  ASSERT_FALSE(report.is_null()) << err;
  EXPECT_EQ(testing::read_text(dir / "v.partial.mp4"), "mine");
}

// A small video keeps its captions to the frame, so that the scene still shows under them.
TEST(ReplayCli, ASmallVideoShowsTheSceneUnderSmallerCaptions) {
  const auto dir = scratch_dir("replay_video_small");
  const std::string recording = short_recording(dir, "lander");
  const auto r = run_mimi("replay " + recording + " --export-video " + (dir / "v.mp4").string() +
                          " --episodes 1 --video-width 160 --video-height 120");
  ASSERT_EQ(r.status, 0) << r.err;
  cv::VideoCapture capture((dir / "v.mp4").string());
  cv::Mat frame;
  ASSERT_TRUE(capture.read(frame));
  EXPECT_EQ(frame.size(), cv::Size(160, 120));
  // The lander's grey ground fills the bottom of the frame, under the captions' 20 pixels.
  cv::Mat ground;
  cv::inRange(frame(cv::Rect(0, 20, 160, 100)), cv::Scalar(180, 180, 180),
              cv::Scalar(235, 235, 235), ground);
  EXPECT_GT(cv::countNonZero(ground), 160 * 10);
  // An odd size is refused (MPEG-4 rounded it down without a word).
  testing::expect_refused(run_mimi("replay " + recording + " --export-video " +
                                   (dir / "odd.mp4").string() + " --video-width 161 --json"),
                          "only even sizes");
  EXPECT_FALSE(std::filesystem::exists(dir / "odd.mp4"));
}

// A state edited to one the task cannot reach is still valid JSON: the episode is shown as it
// re-simulates, and said to depart from the recording.
TEST(ReplayCli, AnEpisodeThatDepartsFromItsRecordedStatesIsShownAndSaidToDepart) {
  const auto dir = scratch_dir("replay_video_departed");
  const std::string recording = short_recording(dir);
  ASSERT_EQ(testing::exec_sql(recording,
                              "UPDATE steps SET state = '[2.0, 0.5]' WHERE episode_id = 3 "
                              "AND t = 2"),
            1);
  const auto [report, err] = export_video(recording, dir, "2-4");
  ASSERT_FALSE(report.is_null());
  EXPECT_EQ(report["episodes"], 3);
  EXPECT_TRUE(report["damaged_episodes"].empty());
  EXPECT_EQ(report["departed_episodes"], nlohmann::json::parse(R"([{"episode": 3, "step": 2}])"));
  EXPECT_NE(err.find("episode 3: the re-simulation departs from the recorded states at step 2"),
            std::string::npos)
      << err;
}

TEST(ReplayCli, ADamagedEpisodeIsASecondSayingWhyAndTheOthersAreExported) {
  const auto dir = scratch_dir("replay_video_damaged");
  const std::string recording = short_recording(dir);
  ASSERT_EQ(testing::exec_sql(recording,
                              "UPDATE steps SET state = '[0.5]' WHERE episode_id = 3 "
                              "AND t = 2"),
            1);
  const auto [report, err] = export_video(recording, dir, "2-4");
  ASSERT_FALSE(report.is_null());
  EXPECT_EQ(report["episodes"], 2);
  ASSERT_EQ(report["damaged_episodes"].size(), 1u);
  EXPECT_EQ(report["damaged_episodes"][0]["episode"], 3);
  EXPECT_NE(report["damaged_episodes"][0]["why"].get<std::string>().find("steps.state"),
            std::string::npos);
  EXPECT_NE(err.find("episode 3 cannot be shown"), std::string::npos) << err;
  const ReplayIndex index = load_replay_index(recording);
  const int second = static_cast<int>(report["fps"].get<double>() + 0.5);
  const int expected =
      index.items[1].episode.length + 1 + second + index.items[3].episode.length + 1;
  EXPECT_EQ(report["frames"], expected);
  EXPECT_EQ(video_frames(dir).first, expected);
}

TEST(ReplayCli, BadVideoRequestsLeaveNoFile) {
  const auto dir = scratch_dir("replay_video_bad");
  const std::string recording = short_recording(dir);
  std::filesystem::create_directory(dir / "folder.mp4");
  for (const std::string& args : {" --export-video " + (dir / "v.avi").string(),
                                  " --export-video " + (dir / "v.mp4").string() + " --episodes 99",
                                  " --export-video " + (dir / "missing" / "v.mp4").string(),
                                  " --export-video " + (dir / "folder.mp4").string(),
                                  // a window's flag would be ignored by the video: refused
                                  " --export-video " + (dir / "v.mp4").string() + " --speed 2",
                                  " --export-video " + (dir / "v.mp4").string() + " --episode 2",
                                  // and a video's flag without a video
                                  std::string(" --episodes 2"), std::string(" --json")}) {
    const auto r = run_mimi("replay " + recording + args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::count_lines(r.err), 1) << r.err;
  }
  EXPECT_FALSE(std::filesystem::exists(dir / "v.mp4"));
  EXPECT_FALSE(std::filesystem::exists(dir / "v.avi"));
  EXPECT_TRUE(testing::partial_files(dir).empty());
}

TEST(ReplayCli, AVideoAlreadyThereIsReplacedOnlyWithForce) {
  const auto dir = scratch_dir("replay_video_exists");
  const std::string recording = short_recording(dir);
  std::ofstream(dir / "v.mp4") << "an earlier export";
  const std::string args = "replay " + recording + " --export-video " + (dir / "v.mp4").string();
  testing::expect_refused(run_mimi(args), "exists; pass --force to replace it");
  EXPECT_EQ(testing::read_text(dir / "v.mp4"), "an earlier export");
  ASSERT_EQ(run_mimi(args + " --force").status, 0);
  EXPECT_GT(video_frames(dir).first, 0);
}

// Ctrl-C or a kill in the middle of a long export leaves neither the video nor its partial file.
TEST(ReplayCli, AnExportEndedBySignalLeavesNoFile) {
  const auto dir = scratch_dir("replay_video_signal");
  const std::string recording = short_recording(dir, "lander");
  for (int signal : {SIGINT, SIGTERM}) {
    // The largest frames: seconds of encoding, so the signal comes while the file is written.
    const pid_t pid =
        testing::spawn_mimi({"replay", recording, "--export-video", (dir / "v.mp4").string(),
                             "--video-width", "4096", "--video-height", "4096"});
    bool writing = false;
    for (int i = 0; i < 20000 && !writing; ++i) {
      writing = !testing::partial_files(dir).empty();
      if (!writing) ::usleep(1000);
    }
    ::kill(pid, signal);
    EXPECT_EQ(testing::wait_for(pid), -1) << signal;
    EXPECT_TRUE(writing) << "the export ended before the signal";
    EXPECT_TRUE(testing::partial_files(dir).empty()) << signal;
    EXPECT_FALSE(std::filesystem::exists(dir / "v.mp4")) << signal;
  }
}

}  // namespace
}  // namespace mimi
