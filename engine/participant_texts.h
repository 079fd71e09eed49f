// What the participant reads, in the study's language: the instructions, the status lines, the
// questionnaire's statements and buttons. English by default; a study config's
// "participant_texts" gives a translation (assets/participant_texts_en.json lists every key).
// A text may hold {name} placeholders, filled in where it is shown; a translation must keep
// exactly the English text's placeholders.
#pragma once

#include <initializer_list>
#include <map>
#include <nlohmann/json.hpp>
#include <string>
#include <string_view>
#include <utility>

namespace mimi {

class ParticipantTexts {
 public:
  ParticipantTexts();  // English

  // A translation: an object of every key to its text. Throws std::invalid_argument naming the
  // key at fault: unknown, missing, not a string, or with other placeholders than the English.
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
  bool operator==(const ParticipantTexts&) const = default;

 private:
  std::map<std::string, std::string, std::less<>> texts_;
};

}  // namespace mimi
