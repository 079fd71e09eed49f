#include "app/gui/participant_screens.h"

#include <imgui_internal.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "app/gui/bidi_text.h"
#include "app/gui/scene_draw.h"
#include "app/gui/soft_wrap.h"

namespace mimi {

namespace {
// Each screen is a window of its own, which appears as the session moves on: it must not take
// the keyboard then, or the experimenter's note line lost it and the rest of the note went to
// the participant's screen (digits answered the questionnaire).
constexpr ImGuiWindowFlags kFullWindow =
    ImGuiWindowFlags_NoDecoration | ImGuiWindowFlags_NoMove | ImGuiWindowFlags_NoSavedSettings |
    ImGuiWindowFlags_NoBringToFrontOnFocus | ImGuiWindowFlags_NoFocusOnAppearing;

// A centred column of readable width (max_width at the usual text size, scaled with the text),
// from a fraction of the window height down; a child window, so that wrapping and centring
// measure the column, not the window. What does not fit scrolls (large text in a small window).
void begin_column(const GuiFonts& fonts, float top_fraction, float max_width = 900.0f) {
  const ImVec2 size = ImGui::GetWindowSize();
  const float width = std::min(max_width * fonts.scale, size.x - 80.0f);
  ImGui::SetCursorPos(ImVec2((size.x - width) / 2, size.y * top_fraction));
  ImGui::BeginChild("##column", ImVec2(width, size.y * (1 - top_fraction) - 20), false,
                    ImGuiWindowFlags_NoBackground);
}

// Vertical space, scaled with the text.
void space(const GuiFonts& fonts, float height) {
  ImGui::Dummy(ImVec2(0, height * fonts.scale));
}
void end_column() {
  ImGui::EndChild();
}

// A big button centred in the column.
bool big_button(const GuiFonts& fonts, const std::string& text, bool enabled = true) {
  const std::string shown = visual_text(text);
  const char* label = shown.c_str();
  ImGui::PushFont(fonts.large);
  const ImVec2 size(std::max(260.0f * fonts.scale, ImGui::CalcTextSize(label).x + 60 * fonts.scale),
                    ImGui::GetFontSize() * 2.0f);
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + (ImGui::GetContentRegionAvail().x - size.x) / 2);
  if (!enabled) ImGui::BeginDisabled();
  ImGui::PushStyleColor(ImGuiCol_Button, IM_COL32(40, 110, 200, 255));
  ImGui::PushStyleColor(ImGuiCol_ButtonHovered, IM_COL32(60, 135, 230, 255));
  const bool pressed = ImGui::Button(label, size);
  ImGui::PopStyleColor(2);
  if (!enabled) ImGui::EndDisabled();
  ImGui::PopFont();
  return pressed && enabled;
}

// Past the first n code points of a UTF-8 text (or at its end).
const char* after_code_points(const char* text, int n) {
  for (; n > 0 && *text; --n) {
    ++text;
    while ((*text & 0xC0) == 0x80) ++text;  // the rest of this code point's bytes
  }
  return text;
}

// The keyboard's place in the questionnaire: a statement's choices, or the answer field.
void outline(const GuiFonts& fonts, ImVec2 min, ImVec2 max) {
  const float pad = 4 * fonts.scale;
  ImDrawList* draw = ImGui::GetWindowDrawList();
  draw->PushClipRectFullScreen();  // the outline goes round a table cell's edge
  draw->AddRect(ImVec2(min.x - pad, min.y - pad), ImVec2(max.x + pad, max.y + pad),
                ImGui::GetColorU32(gui_colors::kGood), 4 * fonts.scale, 0, 3 * fonts.scale);
  draw->PopClipRect();
}

// What the answer field's callback reads and writes: the caret, and how the field wraps.
struct AnswerEditing {
  const ImFont* font;
  float size, wrap_width;
  int cursor = -1;  // set while the field is being typed in (ImGui calls back only then)
};

int on_answer_edit(ImGuiInputTextCallbackData* data) {
  AnswerEditing& editing = *static_cast<AnswerEditing*>(data->UserData);
  if (data->EventFlag == ImGuiInputTextFlags_CallbackCharFilter) {
    // A line break (pasted, or Ctrl+Enter) or a tab (pasted, or the Tab key) is a space: the
    // answer is one paragraph.
    if (data->EventChar == '\n' || data->EventChar == '\t') data->EventChar = ' ';
    return 0;
  }
  editing.cursor = data->CursorPos;
  // Every frame while typed in: an edit, or a new width (a text size, a resized window).
  if (!(data->Flags & ImGuiInputTextFlags_ReadOnly) &&
      soft_wrap(data->Buf, editing.font, editing.size, editing.wrap_width))
    data->BufDirty = true;
  return 0;
}

}  // namespace

bool draw_answer_field(ImFont* font, char* answer, std::size_t capacity, float width, float lines,
                       bool read_only) {
  ImGui::PushFont(font);
  const float size = ImGui::GetFontSize();
  const ImU32 color = ImGui::GetColorU32(ImGuiCol_Text);
  const bool right_to_left = has_right_to_left(answer);
  if (right_to_left) {
    ImGui::PushStyleColor(ImGuiCol_Text, IM_COL32(0, 0, 0, 0));
    ImGui::PushStyleColor(ImGuiCol_TextSelectedBg, IM_COL32(0, 0, 0, 0));
  }
  const ImGuiStyle& style = ImGui::GetStyle();
  // Room for the scroll bar always, so that a line does not re-wrap when the bar comes.
  AnswerEditing editing{font, size, width - 2 * style.FramePadding.x - style.ScrollbarSize - 1};
  // Wrapped here unless ImGui holds the text being typed (the callback wraps that): the same
  // answer can show in the dashboard's field at another width.
  const ImGuiID id = ImGui::GetID("##strategy");
  const bool typing = ImGui::GetActiveID() == id;
  if (read_only || !typing) soft_wrap(answer, font, size, editing.wrap_width);
  // Escape would put back the text the field had when it was clicked (ImGui 1.86 has no flag
  // against it): what was typed stays. Enter ends the answer (the keyboard then submits).
  const std::string typed_so_far = typing ? answer : "";
  ImGui::InputTextMultiline(
      "##strategy", answer, capacity, ImVec2(width, size * lines),
      (read_only ? ImGuiInputTextFlags_ReadOnly : 0) | ImGuiInputTextFlags_CallbackAlways |
          ImGuiInputTextFlags_CallbackEdit | ImGuiInputTextFlags_CallbackCharFilter |
          ImGuiInputTextFlags_CtrlEnterForNewLine | ImGuiInputTextFlags_AllowTabInput,
      on_answer_edit, &editing);
  if (typing && ImGui::IsItemDeactivated() &&
      ImGui::IsKeyPressed(ImGui::GetKeyIndex(ImGuiKey_Escape)))
    std::snprintf(answer, capacity, "%s", typed_so_far.c_str());
  // A field scrolled out of sight (the window made smaller, the text larger) takes no keys, and
  // ImGui would let it go: it keeps the keyboard, and its window scrolls back to it.
  if (typing && !ImGui::IsItemVisible()) {
    ImGui::KeepAliveID(id);
    ImGui::SetScrollHereY(0.5f);
  }
  const int cursor = editing.cursor;
  bool caret_in_right_to_left = false;
  if (right_to_left) {
    ImGui::PopStyleColor(2);
    const std::string typed = answer;
    const ImVec2 pad = ImGui::GetStyle().FramePadding, min = ImGui::GetItemRectMin(),
                 max = ImGui::GetItemRectMax();
    const std::vector<VisualLine> lines =
        visual_lines(typed, font, size, max.x - min.x - 2 * pad.x);
    // More lines than fit: the last ones show, as ImGui scrolls to the caret.
    const float y =
        min.y + pad.y -
        std::max(0.0f, static_cast<float>(lines.size()) * size - (max.y - min.y - 2 * pad.y));
    ImDrawList* list = ImGui::GetWindowDrawList();
    list->PushClipRect(min, max, true);
    const float left = min.x + pad.x, right = max.x - pad.x;
    draw_lines(list, font, size, color, lines, left, right, y, false);
    const CaretPlace at = cursor >= 0 ? caret_place(lines, cursor) : CaretPlace{};
    if (at.line >= 0 && !read_only) {  // being typed in: the caret, where the next letter goes
      const VisualLine& line = lines[at.line];
      const float x = line_x(font, size, line, left, right, false) +
                      font->CalcTextSizeA(size, FLT_MAX, 0, line.text.c_str(),
                                          after_code_points(line.text.c_str(), at.before))
                          .x;
      const float top = y + size * at.line;
      list->AddLine(ImVec2(x, top), ImVec2(x, top + size), color);
      caret_in_right_to_left = line.right_to_left;
    }
    list->PopClipRect();
  }
  ImGui::PopFont();
  return caret_in_right_to_left;
}

namespace {
std::string device_instructions(const ParticipantTexts& t, const std::string& task,
                                const std::string& device) {
  if (device == "keyboard") return t("instructions_keyboard");
  if (device == "udp")
    return t(task == "lander" ? "instructions_stream_lander" : "instructions_stream_cursor");
  return t(task == "lander" ? "instructions_hand" : "instructions_mouse");
}
}  // namespace

ImDrawList* begin_participant_window(const char* id) {
  const ImGuiViewport* viewport = ImGui::GetMainViewport();
  ImGui::SetNextWindowPos(viewport->Pos);
  ImGui::SetNextWindowSize(viewport->Size);
  ImGui::PushStyleVar(ImGuiStyleVar_WindowBorderSize, 0.0f);
  ImGui::Begin(id, nullptr, kFullWindow);
  ImGui::PopStyleVar();
  return ImGui::GetWindowDrawList();
}

void end_participant_window() {
  ImGui::End();
}

std::string phase_title(const ParticipantTexts& t, const std::string& phase,
                        const std::string& order) {
  if (phase == "practice") return t("practice_title");
  const std::size_t part = order.find(phase);
  return t("part_title", {{"part", part == std::string::npos ? "?" : std::to_string(part + 1)},
                          {"parts", std::to_string(order.size())}});
}

namespace {
// The Start button with its hint under it, closing the column and the window: true when the
// participant goes on (the button, or the space bar). A simulated participant's gate passes by
// itself, so there the button does nothing and the hint says so.
bool start_and_close(const GuiFonts& fonts, const ParticipantTexts& t, bool simulated,
                     bool space_pressed, const char* simulated_hint) {
  space(fonts, 40);
  const bool pressed = big_button(fonts, t("start_button")) || space_pressed;
  space(fonts, 12);
  centered_text(fonts.small, gui_colors::kMuted, simulated ? simulated_hint : t("start_hint"));
  end_column();
  end_participant_window();
  return pressed && !simulated;
}
}  // namespace

bool draw_instructions(const GuiFonts& fonts, const ParticipantTexts& t, const std::string& task,
                       const std::string& device, const std::string& phase,
                       const std::string& order, int episodes_per_block, bool simulated,
                       bool space_pressed) {
  begin_participant_window("##instructions");
  begin_column(fonts, 0.16f);
  centered_text(fonts.title, gui_colors::kText, phase_title(t, phase, order));
  space(fonts, 24);
  const std::string instructions = device_instructions(t, task, device);
  if (phase == "practice")
    wrapped_text(fonts.large, gui_colors::kText,
                 t("practice_intro", {{"instructions", instructions}}));
  else
    wrapped_text(fonts.large, gui_colors::kText,
                 t("phase_intro", {{"instructions", instructions},
                                   {"episodes", std::to_string(episodes_per_block)}}));
  space(fonts, 16);
  wrapped_text(fonts.large, gui_colors::kMuted,
               t(task == "lander" ? "goal_lander" : "goal_cursor"));
  return start_and_close(fonts, t, simulated, space_pressed,
                         "Simulated participant: starts by itself");
}

bool draw_rest(const GuiFonts& fonts, const ParticipantTexts& t, const LiveView& view,
               bool simulated, bool space_pressed) {
  begin_participant_window("##rest");
  begin_column(fonts, 0.26f);
  const SessionProgress& p = view.progress;
  centered_text(fonts.large, gui_colors::kMuted,
                t("block_done", {{"block", std::to_string(p.phase_block + 1)},
                                 {"blocks", std::to_string(p.phase_blocks)}}));
  space(fonts, 16);
  centered_text(fonts.title, gui_colors::kText, t("rest_title"));
  space(fonts, 24);
  wrapped_text(fonts.large, gui_colors::kText, t("rest_text"));
  if (view.rest_seconds_left > 0) {  // the shortest rest has not passed: no Start yet
    space(fonts, 40);
    const int seconds = static_cast<int>(std::ceil(view.rest_seconds_left));
    centered_text(fonts.large, gui_colors::kMuted,
                  t("rest_wait", {{"seconds", std::to_string(seconds)}}));
    end_column();
    end_participant_window();
    return false;
  }
  return start_and_close(fonts, t, simulated, space_pressed,
                         "Simulated participant: goes on by itself");
}

bool draw_calibration(const GuiFonts& fonts, const ParticipantTexts& t, ImTextureID preview,
                      float aspect, const std::string& status, bool enter_pressed) {
  begin_participant_window("##calibration");
  begin_column(fonts, 0.06f, 1000.0f);
  centered_text(fonts.title, gui_colors::kText, t("calibration_title"));
  space(fonts, 12);
  wrapped_text(fonts.large, gui_colors::kText, t("calibration_text"));
  space(fonts, 12);
  const float h = ImGui::GetIO().DisplaySize.y * 0.4f, w = h * aspect;
  ImGui::SetCursorPosX(ImGui::GetCursorPosX() + (ImGui::GetContentRegionAvail().x - w) / 2);
  if (preview)
    ImGui::Image(preview, ImVec2(w, h));
  else
    ImGui::Dummy(ImVec2(w, h));
  space(fonts, 8);
  centered_text(fonts.small, gui_colors::kMuted, status);
  space(fonts, 12);
  const bool done = big_button(fonts, t("calibration_done_button")) || enter_pressed;
  space(fonts, 8);
  centered_text(fonts.small, gui_colors::kMuted, t("calibration_hint"));
  end_column();
  end_participant_window();
  return done;
}

void draw_task(const GuiFonts& fonts, const ParticipantTexts& t, const LiveView& view,
               const std::string& order) {
  ImDrawList* list = begin_participant_window("##task");
  const ImVec2 size = ImGui::GetWindowSize();
  const SessionProgress& p = view.progress;
  // Status line: the phase and the block, never the interface.
  std::string status = phase_title(t, p.phase, order);
  if (p.phase != "practice")
    status += "   ·   " + t("block_status", {{"block", std::to_string(p.phase_block + 1)},
                                             {"blocks", std::to_string(p.phase_blocks)}});
  ImGui::SetCursorPos(ImVec2(0, 14));
  centered_text(fonts.large, gui_colors::kMuted, status);
  // The task area: as large as fits under the status line (on as many lines as it took, at a
  // large text size in a small window), centred on the window's centre.
  const float top = ImGui::GetCursorPosY() + 10.0f;
  const float half_h = std::min(size.y / 2 - top, size.y / 2 - 20.0f);
  const float aspect = view.scene.items.empty()
                           ? 1.0f
                           : (view.scene.world_max.x() - view.scene.world_min.x()) /
                                 (view.scene.world_max.y() - view.scene.world_min.y());
  const float half_w = std::min(size.x / 2 - 20.0f, half_h * aspect);
  const ImVec2 centre(size.x / 2, size.y / 2);
  const ImVec2 min(centre.x - half_w, centre.y - half_w / aspect),
      max(centre.x + half_w, centre.y + half_w / aspect);
  if (view.scene.items.empty()) {
    ImGui::SetCursorPos(ImVec2(0, centre.y - 20));
    centered_text(fonts.large, gui_colors::kMuted, t("get_ready"));
  } else {
    draw_scene(list, view.scene, min, max, fonts.large);
  }
  end_participant_window();
}

void draw_between_blocks(const GuiFonts& fonts, const ParticipantTexts& t, const LiveView& view,
                         double seconds) {
  ImDrawList* list = begin_participant_window("##between");
  const SessionProgress& p = view.progress;
  begin_column(fonts, 0.30f);
  centered_text(fonts.title, gui_colors::kText,
                t("block_done", {{"block", std::to_string(p.phase_block + 1)},
                                 {"blocks", std::to_string(p.phase_blocks)}}));
  space(fonts, 28);
  const bool last = p.phase_block + 1 == p.phase_blocks;
  if (view.progress.next_ready) {
    centered_text(fonts.large, gui_colors::kMuted,
                  t(last ? "questions_follow" : "next_block_soon"));
  } else {
    centered_text(fonts.large, gui_colors::kMuted, t("preparing_next_block"));
    space(fonts, 30);
    const ImVec2 at = ImGui::GetCursorScreenPos();
    draw_spinner(list, ImVec2(at.x + ImGui::GetContentRegionAvail().x / 2, at.y + 30 * fonts.scale),
                 26.0f * fonts.scale, gui_colors::kAccent, seconds);
    space(fonts, 60);
  }
  end_column();
  end_participant_window();
}

bool QuestionnaireForm::complete() const {
  return std::all_of(likert.begin(), likert.end(), [](int v) { return v >= 1 && v <= 7; });
}

bool draw_questionnaire(const GuiFonts& fonts, const ParticipantTexts& t, QuestionnaireForm& form,
                        const std::string& title, bool simulated) {
  begin_participant_window("##questionnaire");
  begin_column(fonts, 0.04f, 1100.0f);
  centered_text(fonts.title, gui_colors::kText, title);
  space(fonts, 10);
  // One row per statement: the statement on the left, the seven choices on the right. Statements
  // written right to left mirror it all, as questionnaires in those languages do: the statement
  // on the right, and the scale running from 1 (strongly disagree) at the right to 7 at the left.
  // The recorded answer is the same number either way.
  const bool mirrored = has_right_to_left(t("likert_1"));
  const float width = ImGui::GetContentRegionAvail().x;
  ImGui::PushFont(fonts.large);
  const float gap = 8.0f * fonts.scale;
  float button = ImGui::GetFontSize() * 1.6f;
  ImGui::PopFont();
  // Large type in a small window leaves the statements no room beside the choices (a letter a
  // line at 300%): then each statement has the width to itself, its choices under it, and the
  // buttons shrink to fit a row.
  const bool stacked = width - (7 * button + 6 * gap) < 0.45f * width;
  if (stacked) button = std::min(button, (width - 6 * gap) / 7);
  const float choices = 7 * button + 6 * gap;
  bool keyboard_moved = false;  // this frame: the keyboard's place shows, scrolled to if need be
  const auto draw_anchors = [&] {
    ImGui::PushFont(fonts.small);
    const float x = ImGui::GetCursorPosX();
    const std::string left = visual_text(t(mirrored ? "strongly_agree" : "strongly_disagree")),
                      right = visual_text(t(mirrored ? "strongly_disagree" : "strongly_agree"));
    ImGui::TextColored(ImColor(gui_colors::kMuted), "%s", left.c_str());
    // Over the scale's two ends, or one under the other where the row is too narrow for both.
    const float right_width = ImGui::CalcTextSize(right.c_str()).x;
    if (ImGui::GetItemRectSize().x + gap + right_width <= choices) ImGui::SameLine();
    ImGui::SetCursorPosX(x + std::max(0.0f, choices - right_width));
    ImGui::TextColored(ImColor(gui_colors::kMuted), "%s", right.c_str());
    ImGui::PopFont();
  };
  // The digits in the large type, or the small one when the buttons shrank below it.
  ImGui::PushFont(fonts.large);
  ImFont* const digits = ImGui::GetFontSize() * 1.15f <= button ? fonts.large : fonts.small;
  ImGui::PopFont();
  const auto draw_choices = [&](int item) {
    ImGui::PushFont(digits);
    ImVec2 first{}, last{};
    for (int i = 1; i <= 7; ++i) {
      const int v = mirrored ? 8 - i : i;
      if (i > 1) ImGui::SameLine(0, gap);
      const bool chosen = form.likert[item] == v;
      ImGui::PushStyleColor(ImGuiCol_Button,
                            chosen ? IM_COL32(40, 110, 200, 255) : IM_COL32(50, 52, 60, 255));
      ImGui::PushStyleColor(ImGuiCol_ButtonHovered,
                            chosen ? IM_COL32(60, 135, 230, 255) : IM_COL32(75, 78, 90, 255));
      ImGui::PushID(v);
      if (ImGui::Button(std::to_string(v).c_str(), ImVec2(button, button)) && !simulated) {
        form.likert[item] = v;
        // A digit key then answers the next statement, as after a key: it overwrote this one.
        form.keyboard_item = std::min(3, item + 1);
      }
      if (i == 1) first = ImGui::GetItemRectMin();
      if (i == 7) last = ImGui::GetItemRectMax();
      ImGui::PopID();
      ImGui::PopStyleColor(2);
    }
    if (form.keyboard_used && item == form.keyboard_item)
      outline(fonts, ImVec2(std::min(first.x, last.x), first.y),
              ImVec2(std::max(first.x, last.x), last.y));
    if (keyboard_moved && item == form.keyboard_item) ImGui::SetScrollHereY(0.5f);  // large text
    ImGui::PopFont();
  };
  const auto statement = [&](int item) { return t("likert_" + std::to_string(item + 1)); };
  // The keys, while no text field has them (digits typed in the answer are the answer's).
  const ImGuiIO& io = ImGui::GetIO();
  bool enter_pressed = false;
  bool type_answer = false;  // Down went from the last statement to the answer: it takes the keys
  const int keyboard_was = form.keyboard_item;
  if (!simulated && !io.WantTextInput) {
    const auto pressed = [](ImGuiKey key) { return ImGui::IsKeyPressed(ImGui::GetKeyIndex(key)); };
    if (pressed(ImGuiKey_DownArrow)) {
      form.keyboard_item = std::min(kAnswerField, form.keyboard_item + 1);
      type_answer = form.keyboard_item == kAnswerField;
    }
    if (pressed(ImGuiKey_UpArrow)) form.keyboard_item = std::max(0, form.keyboard_item - 1);
    if (pressed(ImGuiKey_DownArrow) || pressed(ImGuiKey_UpArrow)) form.keyboard_used = true;
    for (const ImWchar c : io.InputQueueCharacters)
      if (c >= '1' && c <= '7' && form.keyboard_item < kAnswerField) {
        form.likert[form.keyboard_item] = c - '0';
        form.keyboard_item = std::min(3, form.keyboard_item + 1);
        form.keyboard_used = true;
      }
    enter_pressed = pressed(ImGuiKey_Enter) || pressed(ImGuiKey_KeyPadEnter);
  }
  keyboard_moved = form.keyboard_item != keyboard_was;
  if (stacked) {
    const float indent = (width - choices) / 2;  // the choices centred under their statement
    for (int item = 0; item < 4; ++item) {
      ImGui::PushID(item);
      wrapped_text(fonts.large, gui_colors::kText, statement(item));
      const float x = ImGui::GetCursorPosX();
      ImGui::SetCursorPosX(x + indent);
      draw_anchors();
      ImGui::SetCursorPosX(x + indent);
      draw_choices(item);
      space(fonts, 8);
      ImGui::PopID();
    }
  }
  const auto statement_column = [&] { ImGui::TableSetColumnIndex(mirrored ? 1 : 0); };
  const auto choices_column = [&] { ImGui::TableSetColumnIndex(mirrored ? 0 : 1); };
  ImGui::PushStyleVar(ImGuiStyleVar_CellPadding, ImVec2(8 * fonts.scale, 7 * fonts.scale));
  if (!stacked && ImGui::BeginTable("##likert", 2, ImGuiTableFlags_None)) {
    if (mirrored) ImGui::TableSetupColumn("choices", ImGuiTableColumnFlags_WidthFixed, choices);
    ImGui::TableSetupColumn("statement", ImGuiTableColumnFlags_WidthStretch);
    if (!mirrored) ImGui::TableSetupColumn("choices", ImGuiTableColumnFlags_WidthFixed, choices);
    ImGui::TableNextRow();
    choices_column();
    draw_anchors();
    for (int item = 0; item < 4; ++item) {
      ImGui::PushID(item);
      ImGui::TableNextRow(ImGuiTableRowFlags_None, button + 8 * fonts.scale);
      statement_column();
      const float text_h = wrapped_text_height(fonts.large, statement(item));
      ImGui::SetCursorPosY(ImGui::GetCursorPosY() + std::max(0.0f, (button - text_h) / 2));
      wrapped_text(fonts.large, gui_colors::kText, statement(item));
      choices_column();
      draw_choices(item);
      ImGui::PopID();
    }
    ImGui::EndTable();
  }
  ImGui::PopStyleVar();
  space(fonts, 6);
  wrapped_text(fonts.large, gui_colors::kText, t("strategy_question"));
  if (type_answer) ImGui::SetKeyboardFocusHere();
  form.typing_right_to_left = draw_answer_field(fonts.large, form.strategy.data(),
                                                form.strategy.size(), width, 3.6f, simulated);
  if (form.keyboard_used && form.keyboard_item == kAnswerField && !ImGui::IsItemActive())
    outline(fonts, ImGui::GetItemRectMin(), ImGui::GetItemRectMax());
  if (keyboard_moved && form.keyboard_item == kAnswerField) ImGui::SetScrollHereY(0.5f);
  space(fonts, 10);
  const bool submit = big_button(fonts, t("submit_button"), form.complete() && !simulated) ||
                      (enter_pressed && form.complete());
  space(fonts, 2);
  if (!form.complete())
    centered_text(fonts.small, gui_colors::kMuted, t("answer_all"));
  else if (simulated)
    centered_text(fonts.small, gui_colors::kMuted, "Simulated participant: submits by itself");
  end_column();
  end_participant_window();
  return submit;
}

namespace {
// A title and a line under it, in the upper third of the window.
void draw_message(const char* id, const GuiFonts& fonts, const std::string& title,
                  const std::string& text) {
  begin_participant_window(id);
  begin_column(fonts, 0.32f);
  centered_text(fonts.title, gui_colors::kText, title);
  space(fonts, 28);
  centered_text(fonts.large, gui_colors::kMuted, text);
  end_column();
  end_participant_window();
}
}  // namespace

void draw_thank_you(const GuiFonts& fonts, const ParticipantTexts& t) {
  draw_message("##thanks", fonts, t("thanks_title"), t("thanks_text"));
}

void draw_paused(const GuiFonts& fonts, const ParticipantTexts& t, PausedBy by) {
  draw_message("##paused", fonts, t("paused_title"),
               t(by == PausedBy::kCamera        ? "paused_camera_text"
                 : by == PausedBy::kWindowClose ? "paused_close_text"
                                                : "paused_text"));
}

void draw_stopped(const GuiFonts& fonts, const ParticipantTexts& t, const std::string& why,
                  const std::string& recording) {
  begin_participant_window("##stopped");
  begin_column(fonts, 0.30f);
  centered_text(fonts.title, gui_colors::kWarn, t("stopped_title"));
  space(fonts, 24);
  wrapped_text(fonts.large, gui_colors::kText, why);
  space(fonts, 16);
  std::string text = t("stopped_text", {{"recording", recording}});
  // In a sentence written right to left, the path would have its leading '/' moved to its end.
  if (has_right_to_left(text)) text = t("stopped_text", {{"recording", isolated(recording)}});
  wrapped_text(fonts.small, gui_colors::kMuted, text);
  end_column();
  end_participant_window();
}

}  // namespace mimi
