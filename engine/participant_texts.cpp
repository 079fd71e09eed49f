#include "engine/participant_texts.h"

#include <spdlog/fmt/fmt.h>

#include <filesystem>
#include <fstream>
#include <set>
#include <stdexcept>

#include "engine/json_file.h"
#include "engine/questionnaire.h"

namespace mimi {

namespace {
const std::map<std::string, std::string, std::less<>>& english() {
  static const std::map<std::string, std::string, std::less<>> texts = {
      {"instructions_mouse",
       "Move the mouse to steer the white dot to the green target. The dot moves in a direction "
       "set by where the pointer is relative to the centre of the window. How the direction is "
       "turned changes from block to block, and the system learns from how you move."},
      {"instructions_keyboard",
       "Hold the keys A/D, S/W, J/L and K/I (four pairs) to control the lander. Which key does "
       "what is not fixed: it changes from block to block, and the system learns from how you "
       "play."},
      {"instructions_hand",
       "Control the lander with your hand. How your hand moves the lander changes from block to "
       "block, and the system learns from how you play."},
      {"instructions_stream_cursor",
       "Steer the white dot to the green target with your device. How your commands move it "
       "changes from block to block, and the system learns from how you move."},
      {"instructions_stream_lander",
       "Control the lander with your device. How your commands move it changes from block to "
       "block, and the system learns from how you play."},
      {"practice_intro", "Let's practise first. {instructions}"},
      {"phase_intro",
       "{instructions} Rounds in each block: {episodes}. There is a short break between blocks."},
      {"goal_cursor", "Reach the target as quickly as you can."},
      {"goal_lander", "Land softly between the two flags."},
      {"practice_title", "Practice"},
      {"part_title", "Part {part} of {parts}"},
      {"start_button", "Start"},
      {"start_hint", "or press the space bar"},
      {"calibration_title", "Hand calibration"},
      {"calibration_text",
       "Hold your hand up to the camera. Open it wide, then touch each fingertip to your thumb, "
       "one after another."},
      {"calibration_hand_found", "Hand found."},
      {"calibration_looking", "Looking for your hand..."},
      {"calibration_done_button", "Done"},
      {"calibration_hint", "The experimenter ends the calibration (or presses Enter)"},
      {"block_status", "Block {block} of {blocks}"},
      {"get_ready", "Get ready"},
      {"block_done", "Block {block} of {blocks} done"},
      {"questions_follow", "Well done. A few questions follow."},
      {"next_block_soon", "Take a breath. The next block starts in a moment."},
      {"preparing_next_block", "Preparing the next block..."},
      {"questionnaire_title", "{part}: a few questions"},
      {"strongly_disagree", "strongly disagree"},
      {"strongly_agree", "strongly agree"},
      {"likert_1", kLikertItems[0]},
      {"likert_2", kLikertItems[1]},
      {"likert_3", kLikertItems[2]},
      {"likert_4", kLikertItems[3]},
      {"strategy_question", kStrategyQuestion},
      {"submit_button", "Submit"},
      {"answer_all", "Please answer all four statements."},
      {"thanks_title", "Thank you!"},
      {"thanks_text", "The session is complete. Please let the experimenter know."},
      {"rest_title", "Time for a break"},
      {"rest_text", "Rest for as long as you like. When you are ready, press Start to go on."},
      {"rest_wait", "You can go on in {seconds} s."},
      {"paused_title", "Paused"},
      {"paused_text", "The experimenter has paused the session. It goes on from here."},
      {"paused_camera_text",
       "The camera has stopped. The session goes on from here once the experimenter has it back."},
      {"paused_close_text",
       "The session waits while the question on the screen is answered. It goes on from here."},
      {"stopped_title", "Session stopped"},
      {"stopped_by_experimenter", "The experimenter stopped the session."},
      {"stopped_text",
       "Every finished episode is saved in {recording}. Start MIMI Studio again to resume this "
       "session."},
  };
  return texts;
}

// The {name} placeholders of a text.
std::set<std::string> placeholders(const std::string& text) {
  std::set<std::string> names;
  for (std::size_t open = text.find('{'); open != std::string::npos;
       open = text.find('{', open + 1)) {
    const std::size_t close = text.find('}', open);
    if (close == std::string::npos) break;
    names.insert(text.substr(open + 1, close - open - 1));
  }
  return names;
}

std::string joined(const std::set<std::string>& names) {
  std::string s;
  for (const std::string& n : names) s += (s.empty() ? "{" : ", {") + n + "}";
  return s.empty() ? "none" : s;
}
}  // namespace

ParticipantTexts::ParticipantTexts() : texts_(english()) {}

ParticipantTexts ParticipantTexts::parse(const nlohmann::json& json) {
  if (!json.is_object())
    throw std::invalid_argument("expected an object of text keys to texts, got " + json.dump());
  ParticipantTexts t;
  for (const auto& [key, value] : json.items()) {
    if (key.starts_with("_")) continue;  // "_comment", "_language" and the like
    const auto it = t.texts_.find(key);
    if (it == t.texts_.end()) throw std::invalid_argument("unknown text key '" + key + "'");
    if (!value.is_string())
      throw std::invalid_argument(key + ": expected a string, got " + value.dump());
    const std::string text = value.get<std::string>();
    // A participant would be shown nothing, or a control character ImGui draws as a box.
    if (text.find_first_not_of(" \t\n") == std::string::npos)
      throw std::invalid_argument(key + ": the text is empty (the English text is \"" + it->second +
                                  "\")");
    for (const char c : text)
      if ((static_cast<unsigned char>(c) < 0x20 && c != '\n') || c == 0x7f)
        throw std::invalid_argument(key +
                                    ": the text holds a control character (only line "
                                    "breaks may)");
    if (placeholders(text) != placeholders(it->second))
      throw std::invalid_argument(key + ": placeholders " + joined(placeholders(text)) +
                                  ", the English text has " + joined(placeholders(it->second)));
    it->second = text;
  }
  for (const auto& [key, text] : english()) {
    if (json.contains(key)) continue;
    if (!kKeysAddedLater.contains(key))
      throw std::invalid_argument("no text for '" + key + "' (English: \"" + text + "\")");
    t.untranslated_.push_back(key);
  }
  return t;
}

std::string ParticipantTexts::operator()(
    std::string_view key,
    std::initializer_list<std::pair<std::string_view, std::string>> values) const {
  const auto it = texts_.find(key);
  if (it == texts_.end()) throw std::logic_error("no participant text '" + std::string(key) + "'");
  std::string text = it->second;
  for (const auto& [name, value] : values) {
    const std::string placeholder = fmt::format("{{{}}}", name);
    for (std::size_t at = text.find(placeholder); at != std::string::npos;
         at = text.find(placeholder, at + value.size()))
      text.replace(at, placeholder.size(), value);
  }
  return text;
}

nlohmann::json ParticipantTexts::to_json() const {
  nlohmann::json j = nlohmann::json::object();
  for (const auto& [key, text] : texts_) j[key] = text;
  return j;
}

bool ParticipantTexts::is_english() const {
  return texts_ == english();
}

ParticipantTexts ParticipantTexts::load(const std::string& path) {
  const nlohmann::json json = read_json_file(path, "a participant texts file");
  try {
    return parse(json);
  } catch (const std::invalid_argument& e) {
    throw std::invalid_argument(path + ": " + e.what());
  }
}

}  // namespace mimi
