// What the participant reads, in the study's language: the instructions, the status lines, the
// questionnaire's statements and buttons. English by default; a study config's
// "participant_texts" gives a translation (assets/participant_texts_en.json lists every key).
// A text may hold {name} placeholders, filled in where it is shown; a translation must keep
// exactly the English text's placeholders.
#pragma once

#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <set>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace mimi {

class ParticipantTexts {
 public:
  ParticipantTexts();  // English

  // The keys added after translations were first made (and recordings kept their texts): a
  // translation, or a recording's texts, may lack them, and then shows them in English.
  static inline const std::set<std::string, std::less<>> kKeysAddedLater = {
      "paused_title", "paused_text",        "rest_title",       "rest_text",
      "rest_wait",    "paused_camera_text", "paused_close_text"};

  // A translation: an object of every key to its text. Throws std::invalid_argument naming the
  // key at fault: unknown, missing (kKeysAddedLater may be), not a string, or with other
  // placeholders than the English.
  static ParticipantTexts parse(const nlohmann::json& json);
  // A translation from a JSON file; std::invalid_argument names the file (and the key).
  static ParticipantTexts load(const std::string& path);

  // The text of key, its placeholders filled from values ({"block", "3"}, ...). An unknown key
  // is a programming error (std::logic_error).
  std::string operator()(
      std::string_view key,
      std::initializer_list<std::pair<std::string_view, std::string>> values = {}) const;

  nlohmann::json to_json() const;
  bool is_english() const;
  // The kKeysAddedLater that the translation parsed lacked: they are shown in English.
  const std::vector<std::string>& untranslated() const { return untranslated_; }
  bool operator==(const ParticipantTexts& other) const { return texts_ == other.texts_; }

 private:
  std::map<std::string, std::string, std::less<>> texts_;
  std::vector<std::string> untranslated_;
};

}  // namespace mimi
