// The screens a participant sees, each filling the window: the phase instructions, the task, the
// between-block screen, the questionnaire and the thank-you screen. Large type, high contrast, in
// the study's language (ParticipantTexts).
#pragma once

#include <array>
#include <string>

#include "app/gui/gui_window.h"
#include "app/gui/session_link.h"
#include "engine/participant_texts.h"

namespace mimi {

// The full-window ImGui window the participant screens draw in; returns its draw list.
ImDrawList* begin_participant_window(const char* id);
void end_participant_window();

// "Part 1 of 2" style names: participants are not told which phase is which.
std::string phase_title(const ParticipantTexts& texts, const std::string& phase,
                        const std::string& order);

// Returns true when the participant starts the phase (the button, or the space bar: space_pressed
// comes from the window's key events, since a press and release within one frame never shows in
// ImGui 1.86's key state).
bool draw_instructions(const GuiFonts& fonts, const ParticipantTexts& texts,
                       const std::string& task, const std::string& device, const std::string& phase,
                       const std::string& order, int episodes_per_block, bool simulated,
                       bool space_pressed);

// The task as it is now, with a status line above it. The task area is centred on the window's
// centre, so the mouse command (from the window centre) starts at the cursor's home.
void draw_task(const GuiFonts& fonts, const ParticipantTexts& texts, const LiveView& view,
               const std::string& order);

// The webcam's calibration, before the practice: the participant opens the hand wide and touches
// each fingertip to the thumb while the camera preview (a texture, 0 before the first frame)
// shows the tracked hand. True when the experimenter ends it (the button, or Enter).
bool draw_calibration(const GuiFonts& fonts, const ParticipantTexts& texts, ImTextureID preview,
                      float aspect, const std::string& status, bool enter_pressed);

void draw_between_blocks(const GuiFonts& fonts, const ParticipantTexts& texts, const LiveView& view,
                         double seconds);

// A rest between blocks (the config's rest_every_blocks): true when the participant goes on (the
// button, or the space bar). Until view.rest_seconds_left runs out, a countdown stands in for the
// button.
bool draw_rest(const GuiFonts& fonts, const ParticipantTexts& texts, const LiveView& view,
               bool simulated, bool space_pressed);

inline constexpr int kAnswerField = 4;  // QuestionnaireForm::keyboard_item past the statements
struct QuestionnaireForm {
  std::string phase;  // the form belongs to this phase; a new phase starts a fresh form
  std::array<int, 4> likert{0, 0, 0, 0};  // 0: not answered yet, else 1..7
  // As the field shows it, wrapped: the answer is without_soft_wraps(strategy).
  std::array<char, 2048> strategy{};
  bool typing_right_to_left = false;  // this frame: the answer has the keyboard, written RTL
  // Answering from the keyboard (a participant without a mouse): Up and Down pick a statement,
  // outlined once a key was used, and 1 to 7 answer it and move on; Down from the last statement
  // goes into the answer field (kAnswerField), which Enter leaves; Enter submits a complete form.
  int keyboard_item = 0;
  bool keyboard_used = false;
  bool complete() const;
};
// A strategy answer's field, `lines` lines of font high, its text kept wrapped at its width
// (soft_wrap.h); Enter ends the answer. ImGui draws what is typed left to right,
// letters unjoined: an answer with a right-to-left letter is drawn over the field in reading order
// instead (the field's own text, caret and selection made invisible), with a caret of its own
// while typing. Returns whether it is being typed in, its caret in a paragraph written right to
// left (the window's arrow keys are then mirrored: GuiWindow::mirror_arrow_keys).
bool draw_answer_field(ImFont* font, char* answer, std::size_t capacity, float width, float lines,
                       bool read_only);
// Returns true when the participant submits a complete form.
bool draw_questionnaire(const GuiFonts& fonts, const ParticipantTexts& texts,
                        QuestionnaireForm& form, const std::string& title, bool simulated);

void draw_thank_you(const GuiFonts& fonts, const ParticipantTexts& texts);
// While the experimenter (or a failed camera) pauses the session, in place of the instructions,
// the task and the between-block screen: the participant is not left before a frozen task. The
// line says who paused it.
void draw_paused(const GuiFonts& fonts, const ParticipantTexts& texts, PausedBy by);
// For the experimenter: the session stopped early (abort or error); committed episodes are kept.
void draw_stopped(const GuiFonts& fonts, const ParticipantTexts& texts, const std::string& why,
                  const std::string& recording);

}  // namespace mimi
