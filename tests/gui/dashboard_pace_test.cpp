// The dashboard's clock of the session's pace (headless: watch_session draws nothing).
#include <gtest/gtest.h>

#include "app/gui/dashboard.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

// A pause is not the session's pace: the time still to go leaves it out, so it no longer grows
// while the session waits.
TEST(DashboardPace, TimePausedIsCountedApartFromTheRun) {
  const std::string recording = (testing::scratch_dir("dashboard_pace") / "s.sqlite").string();
  Dashboard d;
  LiveView view;
  view.started = true;
  watch_session(d, recording, "cursor", view, false, 100.0);
  EXPECT_EQ(d.run_started_at, 100.0);
  watch_session(d, recording, "cursor", view, true, 110.0);
  watch_session(d, recording, "cursor", view, true, 125.0);
  EXPECT_EQ(d.paused_since, 110.0);
  watch_session(d, recording, "cursor", view, false, 140.0);
  EXPECT_EQ(d.paused_seconds, 30.0);
  EXPECT_LT(d.paused_since, 0.0);
  // Paused again when it ends: the clock stops, and so does the pause.
  watch_session(d, recording, "cursor", view, true, 150.0);
  view.ended = true;
  watch_session(d, recording, "cursor", view, true, 155.0);
  EXPECT_EQ(d.run_ended_at, 155.0);
  EXPECT_EQ(d.paused_seconds, 35.0);
  EXPECT_LT(d.paused_since, 0.0);
}

}  // namespace
}  // namespace mimi
