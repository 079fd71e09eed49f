#include "app/gui/dashboard.h"

#include <cmath>
#include <ctime>

#include "app/gui/plot.h"
#include "engine/questionnaire.h"
#include "engine/stats.h"
#include "optimizer/bayes_optimizer.h"

namespace mimi {

namespace {
std::string params_text(const Eigen::VectorXd& p) {
  std::string out;
  for (int i = 0; i < p.size(); ++i) {
    char buf[24];
    std::snprintf(buf, sizeof buf, "%s%.3f", i ? ", " : "", p[i]);
    out += buf;
  }
  return out;
}

std::string clock_text(double seconds) {
  const long s = std::lround(seconds);
  return s < 3600 ? fmt::format("{}:{:02}", s / 60, s % 60)
                  : fmt::format("{}:{:02}:{:02}", s / 3600, s / 60 % 60, s % 60);
}

std::string size_text(double mb) {
  return mb < 1000 ? fmt::format("{:.1f} MB", mb) : fmt::format("{:.1f} GB", mb / 1000);
}

// A wrapped line of the dashboard, in amber when it warns; nothing when empty.
void draw_status_line(const std::string& text, bool warning) {
  if (text.empty()) return;
  if (warning) ImGui::PushStyleColor(ImGuiCol_Text, gui_colors::kWarn);
  ImGui::TextWrapped("%s", text.c_str());
  if (warning) ImGui::PopStyleColor();
}

void draw_disk_use(const SessionDiskUse& u) {
  if (u.free_mb < 0) {
    ImGui::TextColored(ImColor(gui_colors::kWarn), "Disk: free space unknown");
    return;
  }
  const std::string text = size_text(u.free_mb) + " free; the session has written " +
                           size_text(u.written_mb) + ", about " + size_text(u.remaining_mb) +
                           " to come";
  draw_status_line(u.low() ? "Disk nearly full: " + text +
                                 ". Make room now: a full disk stops the session (what it "
                                 "recorded stays)."
                           : "Disk: " + text,
                   u.low());
}

// "14:03:12" in local time, from a note's ISO 8601 UTC stamp (as written, when it is not one).
std::string local_clock(const std::string& utc) {
  std::tm t{};
  if (!strptime(utc.c_str(), "%Y-%m-%dT%H:%M:%S", &t)) return utc;
  const std::time_t when = timegm(&t);
  std::tm local{};
  localtime_r(&when, &local);
  char buf[16];
  std::strftime(buf, sizeof buf, "%H:%M:%S", &local);
  return buf;
}

// The line to type a note in, with its Add button; Enter adds it too and keeps the line.
void draw_note_field(Dashboard& d, NoteWriter& notes, const LiveView& view, bool paused) {
  ImGui::SetNextItemWidth(std::max(120.0f, ImGui::GetContentRegionAvail().x - 70));
  const bool entered =
      ImGui::InputTextWithHint("##note", "Note for the log (Enter adds it)", d.note.data(),
                               d.note.size(), ImGuiInputTextFlags_EnterReturnsTrue);
  d.typing_note = ImGui::IsItemActive();
  if (entered) ImGui::SetKeyboardFocusHere(-1);
  ImGui::SameLine();
  if (!ImGui::Button("Add", ImVec2(60, 0)) && !entered) return;
  try {
    notes.add({utc_now(), d.note.data(), note_where(view.progress, paused)});
    d.note.fill('\0');
  } catch (const std::invalid_argument&) {  // nothing but spaces: nothing to add
  }
}

// The participant's questionnaire, as its screen shows it: the experimenter sees the answers as
// they are given, and can give them, read out and answered by other means, for a participant
// who cannot use the screen (the statements are the English ones). True on Submit.
bool draw_questionnaire_form(QuestionnaireForm& form, bool& typing_right_to_left) {
  ImGui::Separator();
  ImGui::TextWrapped("Questionnaire after phase %s, as the participant answers it:",
                     form.phase.c_str());
  for (int item = 0; item < 4; ++item) {
    ImGui::PushID(item);
    ImGui::TextWrapped("%s", kLikertItems[item]);
    for (int v = 1; v <= 7; ++v) {
      if (v > 1) ImGui::SameLine();
      ImGui::RadioButton(std::to_string(v).c_str(), &form.likert[item], v);
    }
    ImGui::PopID();
  }
  ImGui::TextWrapped("%s", kStrategyQuestion);
  // Drawn in reading order when written right to left, as on the participant's screen.
  typing_right_to_left =
      draw_answer_field(ImGui::GetFont(), form.strategy.data(), form.strategy.size(),
                        ImGui::GetContentRegionAvail().x, 3.5f, false);
  ImGui::BeginDisabled(!form.complete());
  const bool submit = ImGui::Button("Submit the answers for the participant", ImVec2(-1, 0));
  ImGui::EndDisabled();
  ImGui::Separator();
  return submit;
}

// The participant's text size, which the experimenter can change at any time (a participant who
// cannot read it should not have to wait for the next session).
void draw_text_scale_choice(Dashboard& d) {
  ImGui::SameLine();
  ImGui::SetNextItemWidth(190);
  if (!ImGui::BeginCombo("##text_scale", ("Text size " + percent_text(d.text_scale)).c_str(),
                         ImGuiComboFlags_HeightLarge))  // every size shows: no scrolling
    return;
  for (const double scale : kTextScales)
    if (ImGui::Selectable(percent_text(scale).c_str(), scale == d.text_scale) &&
        scale != d.text_scale)
      d.text_scale_picked = scale;
  ImGui::EndCombo();
}

// The notes so far, the newest first; one that could not be recorded in amber, with why.
void draw_note_list(const NoteWriter& notes) {
  const std::vector<NoteWriter::Entry> entries = notes.entries();
  if (entries.empty()) return;
  if (!ImGui::CollapsingHeader(fmt::format("Notes ({})###notes", entries.size()).c_str(),
                               ImGuiTreeNodeFlags_DefaultOpen))
    return;
  for (auto it = entries.rbegin(); it != entries.rend(); ++it) {
    const nlohmann::json& where = it->note.where;
    std::string line = local_clock(it->note.time);
    if (where.contains("block")) line += fmt::format(", block {}", where["block"].dump());
    line += ": " + it->note.text;
    if (it->state == NoteWriter::State::kFailed) line = "Not recorded (" + it->error + "). " + line;
    draw_status_line(line, it->state == NoteWriter::State::kFailed);
  }
}

// The dashboard over the participant view: at the right, closable, movable.
bool begin_overlay(const char* title, bool* visible) {
  const ImVec2 display = ImGui::GetIO().DisplaySize;
  ImGui::SetNextWindowPos(ImVec2(display.x - 20, 20), ImGuiCond_Appearing, ImVec2(1, 0));
  ImGui::SetNextWindowSize(ImVec2(std::min(560.0f, display.x - 40), display.y - 40),
                           ImGuiCond_Appearing);
  ImGui::SetNextWindowBgAlpha(0.96f);
  // Shown (F2) without taking the keyboard: a participant typing the strategy answer goes on.
  return ImGui::Begin(title, visible, ImGuiWindowFlags_NoFocusOnAppearing);
}

// The dashboard filling a window of its own.
bool begin_own_window(const char* id) {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->Pos);
  ImGui::SetNextWindowSize(viewport->Size);
  return ImGui::Begin(id, nullptr,
                      ImGuiWindowFlags_NoTitleBar | ImGuiWindowFlags_NoResize |
                          ImGuiWindowFlags_NoCollapse | ImGuiWindowFlags_NoMove |
                          ImGuiWindowFlags_NoSavedSettings |
                          ImGuiWindowFlags_NoBringToFrontOnFocus);
}
}  // namespace

void watch_session(Dashboard& d, const std::string& recording, const std::string& task,
                   const LiveView& view, bool paused, double now) {
  if (d.run_started_at < 0 && view.started) {
    d.run_started_at = now;
    d.episodes_before_run = view.progress.episodes_done;
  }
  if (d.run_ended_at < 0 && view.ended && d.run_started_at >= 0) d.run_ended_at = now;
  const bool paused_now = paused && d.run_started_at >= 0 && d.run_ended_at < 0;
  if (paused_now && d.paused_since < 0) d.paused_since = now;
  if (!paused_now && d.paused_since >= 0) {
    d.paused_seconds += now - d.paused_since;
    d.paused_since = -1;
  }
  if (now - d.disk_read_at < 2.0) return;
  d.disk =
      session_disk_use(recording, task, view.progress.episodes_done, view.progress.episodes_total);
  d.disk_read_at = now;
  if (d.disk.low() && !d.disk_low_logged && !view.ended)
    spdlog::warn(
        "disk nearly full: {:.1f} MB free, and the rest of the session should write "
        "about {:.1f} MB",
        d.disk.free_mb, d.disk.remaining_mb);
  d.disk_low_logged = d.disk.low();
}

void update_posterior_curve(Dashboard& d) {
  d.gp_theta.clear(), d.gp_mean.clear(), d.gp_lo.clear(), d.gp_hi.clear(), d.obs_theta.clear(),
      d.obs_mi.clear();
  const BlockRecord* last = nullptr;
  for (const BlockRecord& b : d.blocks)
    if (b.phase == "B" && b.optimizer_state.is_object()) last = &b;
  if (!last) return;
  BayesOptimizer opt = BayesOptimizer::from_json(last->optimizer_state);
  if (opt.space().size() != 1) return;
  if (last->mi) opt.tell(last->params, *last->mi);
  if (opt.observations().empty()) return;
  const GaussianProcess gp = opt.posterior();
  const ParamDim& dim = opt.space().dims[0];
  for (int i = 0; i <= 120; ++i) {
    const double theta = dim.low + (dim.high - dim.low) * i / 120.0;
    const GpPrediction p = gp.predict(opt.space().to_unit(Eigen::VectorXd::Constant(1, theta)));
    d.gp_theta.push_back(theta);
    d.gp_mean.push_back(p.mean);
    d.gp_lo.push_back(p.mean - 2 * p.std);
    d.gp_hi.push_back(p.mean + 2 * p.std);
  }
  for (const Observation& o : opt.observations()) {
    d.obs_theta.push_back(o.params[0]);
    d.obs_mi.push_back(o.reward);
  }
}

void draw_dashboard_before_session() {
  begin_own_window("##dashboard");
  ImGui::TextUnformatted("Experimenter dashboard");
  ImGui::TextDisabled("It follows the session once one starts or resumes on the main window.");
  ImGui::End();
}

DashboardAction draw_dashboard(Dashboard& d, const SessionLink& link, const LiveView& view,
                               const FrameStats& frames, const std::string& recording, bool paused,
                               double now, NoteWriter& notes,
                               const std::function<void()>& device_panel) {
  if (link.blocks_if_newer(d.blocks_version, d.blocks)) update_posterior_curve(d);
  d.typing_note = false;  // until the note field is drawn, and has the keyboard
  if (!d.visible) return DashboardAction::kNone;
  DashboardAction action = DashboardAction::kNone;
  const bool open = d.own_window ? begin_own_window("##dashboard")
                                 : begin_overlay("Experimenter dashboard (F2)", &d.visible);
  if (!open) {
    ImGui::End();
    return action;
  }
  // The controls first, where a hurried hand finds them whatever the lines below say.
  const bool held = !view.ended && paused && !d.resume_blocked.empty();  // Resume waits
  if (view.ended) {
    // Stopped (aborted, or by an error) is not a success: amber.
    ImGui::TextColored(ImColor(view.finished ? gui_colors::kGood : gui_colors::kWarn),
                       view.finished ? "Session finished." : "Session stopped.");
  } else {
    ImGui::BeginDisabled(held);
    if (ImGui::Button(paused ? "Resume" : "Pause", ImVec2(120, 0)))
      action = paused ? DashboardAction::kResume : DashboardAction::kPause;
    ImGui::EndDisabled();
    ImGui::SameLine();
    if (ImGui::Button("Abort...", ImVec2(120, 0))) {
      ImGui::OpenPopup("Abort the session?");
      action = DashboardAction::kAbortAsked;
    }
    draw_text_scale_choice(d);
  }
  // As wide as its text, or as the window where that is narrower (its text was cut off).
  ImGui::SetNextWindowSize(ImVec2(std::min(600.0f, ImGui::GetIO().DisplaySize.x - 40), 0));
  if (ImGui::BeginPopupModal("Abort the session?", nullptr, ImGuiWindowFlags_AlwaysAutoResize)) {
    ImGui::TextWrapped(
        "The episode in progress is dropped; every finished episode stays recorded, and the "
        "session can be resumed from the setup screen.");
    if (ImGui::Button("Abort session", ImVec2(160, 0))) {
      action = DashboardAction::kAbort;
      ImGui::CloseCurrentPopup();
    }
    ImGui::SameLine();
    if (ImGui::Button("Keep running", ImVec2(160, 0)) ||
        ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape))) {
      action = DashboardAction::kAbortDeclined;
      ImGui::CloseCurrentPopup();
    }
    ImGui::EndPopup();
  }
  draw_note_field(d, notes, view, paused);
  // What comes and goes sits under the note line, so that the controls and the note line stay
  // where the experimenter's hand expects them.
  if (held) {
    ImGui::PushStyleColor(ImGuiCol_Text, gui_colors::kWarn);
    ImGui::TextWrapped("%s", d.resume_blocked.c_str());
    ImGui::PopStyleColor();
  }
  for (std::size_t i = 0; !view.ended && i < d.screen_moves.size(); ++i)
    if (ImGui::Button(d.screen_moves[i].c_str(), ImVec2(-1, 0)))
      d.screen_move_picked = static_cast<int>(i);
  // For a participant who cannot reach the screen's Start (a BCI or eye-tracker user, say).
  const bool may_go_on = (view.waiting_for == "instructions" && !d.calibrating) ||
                         (view.waiting_for == "rest" && view.rest_seconds_left <= 0);
  if (!view.ended && !paused && may_go_on &&
      ImGui::Button(view.waiting_for == "rest" ? "End the rest for the participant"
                                               : "Start the phase for the participant",
                    ImVec2(-1, 0)))
    action = DashboardAction::kStartForParticipant;
  d.typing_right_to_left = false;
  if (!view.ended && d.questionnaire &&
      draw_questionnaire_form(*d.questionnaire, d.typing_right_to_left))
    action = DashboardAction::kSubmitForParticipant;

  const SessionProgress& p = view.progress;
  ImGui::TextWrapped("Recording: %s", recording.c_str());
  // The camera's calibration shows before a phase's instructions, at their stage.
  ImGui::Text("Stage: %s   phase %s   block %d of %d",
              d.calibrating ? "calibration" : stage_name(p.stage), p.phase.c_str(), p.block + 1,
              p.blocks_total);
  if (view.waiting_for == "rest") {
    ImGui::SameLine();
    if (view.rest_seconds_left > 0)
      ImGui::Text("  (%.0f s of it so far; Start in %.0f s)", view.stage_seconds,
                  std::ceil(view.rest_seconds_left));
    else
      ImGui::Text("  (%.0f s of it so far)", view.stage_seconds);
  }
  ImGui::ProgressBar(
      p.episodes_total ? static_cast<float>(p.episodes_done) / p.episodes_total : 0.0f,
      ImVec2(-1, 0),
      (std::to_string(p.episodes_done) + " / " + std::to_string(p.episodes_total) + " episodes")
          .c_str());
  if (d.run_started_at >= 0) {
    const double elapsed = (d.run_ended_at >= 0 ? d.run_ended_at : now) - d.run_started_at;
    const double paused_for = d.paused_seconds + (d.paused_since >= 0 ? now - d.paused_since : 0);
    const std::optional<double> to_go =
        seconds_to_go(elapsed - paused_for, p.episodes_done - d.episodes_before_run,
                      p.episodes_total - p.episodes_done);
    // A resumed session's clock counts from the resume: the recording has no time for the gap.
    const char* span = d.episodes_before_run > 0 ? " since the resume"
                       : view.ended              ? ""
                                                 : " so far";
    ImGui::Text("Time: %s%s%s", clock_text(elapsed).c_str(), span,
                view.ended || !to_go ? "" : (", about " + clock_text(*to_go) + " to go").c_str());
  }
  if (!d.blocks.empty()) {
    const BlockRecord& b = d.blocks.back();
    ImGui::TextWrapped("Interface: [%s]  (%s)", params_text(b.params).c_str(),
                       b.acquisition.c_str());
  }
  std::vector<double> waits;
  for (const BlockRecord& b : d.blocks)
    if (b.true_reward) waits.push_back(b.wait_seconds);  // set once the worker is done with it
  ImGui::Text("Wait beyond the pause screen: last %.0f ms, p95 %.0f ms",
              waits.empty() ? 0.0 : 1000 * waits.back(),
              waits.empty() ? 0.0 : 1000 * percentile(waits, 0.95));
  ImGui::Text("Display: %.0f FPS, frame p99 %.1f ms, max %.1f ms", frames.fps(),
              frames.percentile_ms(0.99), frames.max_ms());
  draw_status_line(d.input_status, d.input_warning);
  draw_status_line(d.output_status, d.output_warning);
  draw_disk_use(d.disk);
  draw_note_list(notes);
  if (device_panel) device_panel();

  ImGui::Separator();
  PlotSeries mi_a{{}, {}, {}, {}, IM_COL32(160, 160, 170, 255)},
      mi_b{{}, {}, {}, {}, IM_COL32(250, 140, 40, 255)};
  PlotSeries true_a = mi_a, true_b = mi_b;
  // x: the block's number in the session from 1 (the recording's block id, as the replay viewer
  // and the session stream number blocks).
  for (const BlockRecord& b : d.blocks) {
    if (b.phase == "practice" || !b.true_reward) continue;  // not done with yet
    PlotSeries& tr = b.phase == "A" ? true_a : true_b;
    tr.x.push_back(b.id), tr.y.push_back(*b.true_reward);
    if (!b.mi) continue;  // too short to score: its reward shows, no MI
    PlotSeries& mi = b.phase == "A" ? mi_a : mi_b;
    mi.x.push_back(b.id), mi.y.push_back(*b.mi);
    mi.lo.push_back(*b.mi - b.mi_std.value_or(0)), mi.hi.push_back(*b.mi + b.mi_std.value_or(0));
  }
  for (PlotSeries* s : {&mi_a, &mi_b}) s->lines = false;
  for (PlotSeries* s : {&true_a, &true_b}) s->lines = false;
  const float w = ImGui::GetContentRegionAvail().x;
  ImGui::TextColored(ImColor(IM_COL32(160, 160, 170, 255)), "grey: random interfaces (A)");
  ImGui::SameLine();
  ImGui::TextColored(ImColor(IM_COL32(250, 140, 40, 255)), "orange: MIMI (B)");
  PlotAxes mi_axes{"MI score per block (nats, +- std over seeds)", "block"};
  if (mi_a.y.empty() && mi_b.y.empty() && (!true_a.y.empty() || !true_b.y.empty()))
    mi_axes.empty_text = "none of the blocks so far could be scored";
  draw_plot(mi_axes, {mi_a, mi_b}, ImVec2(w, 150));
  draw_plot({"Ground-truth reward per block", "block"}, {true_a, true_b}, ImVec2(w, 150));
  if (!d.gp_theta.empty()) {
    PlotSeries band{d.gp_theta, d.gp_mean, d.gp_lo, d.gp_hi, IM_COL32(90, 160, 255, 255)};
    band.points = false;
    PlotSeries obs{d.obs_theta, d.obs_mi, {}, {}, IM_COL32(250, 140, 40, 255)};
    obs.lines = false;
    PlotAxes axes{"GP posterior over theta (mean +- 2 sd; dots: phase-B MI)", "theta (rad)", 0.0,
                  2 * M_PI};
    draw_plot(axes, {band, obs}, ImVec2(w, 170));
  }
  if (ImGui::BeginTable("blocks", 5,
                        ImGuiTableFlags_Borders | ImGuiTableFlags_ScrollY | ImGuiTableFlags_RowBg,
                        ImVec2(0, std::max(120.0f, ImGui::GetContentRegionAvail().y)))) {
    ImGui::TableSetupScrollFreeze(0, 1);
    for (const char* h : {"block", "params", "MI", "true reward", "wait ms"})
      ImGui::TableSetupColumn(h);
    ImGui::TableHeadersRow();
    for (auto it = d.blocks.rbegin(); it != d.blocks.rend(); ++it) {
      ImGui::TableNextRow();
      ImGui::TableNextColumn();
      ImGui::Text("%s %d", it->phase.c_str(), it->phase_index + 1);
      ImGui::TableNextColumn();
      ImGui::TextUnformatted(params_text(it->params).c_str());
      ImGui::TableNextColumn();
      if (it->mi)
        ImGui::Text("%.3f +- %.3f", *it->mi, it->mi_std.value_or(0));
      else
        ImGui::TextUnformatted(it->true_reward ? "not scored" : "-");
      ImGui::TableNextColumn();
      if (it->true_reward)
        ImGui::Text("%.4f", *it->true_reward);
      else
        ImGui::TextUnformatted("-");
      ImGui::TableNextColumn();
      if (it->true_reward)
        ImGui::Text("%.0f", 1000 * it->wait_seconds);
      else
        ImGui::TextUnformatted("-");
    }
    ImGui::EndTable();
  }
  ImGui::End();
  return action;
}

}  // namespace mimi
