// mimi texts: checks a translation of the participant texts before any participant reads it:
// every key and placeholder (as a study config would), and whether the fonts show every
// character (as the study app would load them).
#include <spdlog/spdlog.h>

#include <memory>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/gui/gui_window.h"
#include "app/gui/text_check.h"

namespace mimi {

namespace {
struct TextsOptions {
  std::string file;
  bool json = false;
};

int run_texts(const TextsOptions& o) {
  const ParticipantTexts texts = ParticipantTexts::load(o.file);
  const TextProblems problems = find_text_problems(texts);
  warn_of_text_problems(problems);
  for (const std::string& key : texts.untranslated())
    spdlog::warn("participant text '{}' is not in {}: it is shown in English (\"{}\")", key, o.file,
                 texts(key));
  nlohmann::json missing = nlohmann::json::object();
  for (const auto& [key, characters] : problems.missing) missing[key] = code_points(characters);
  print_report({{"file", o.file},
                {"texts", texts.to_json().size()},
                {"english", texts.is_english()},
                {"fallback_font", needs_fallback(glyphs_of(texts)) ? fallback_font_file() : ""},
                {"missing", missing},
                {"right_to_left", problems.right_to_left},
                {"untranslated", texts.untranslated()},
                {"shown_as_written", problems.none()}},
               o.json);
  return 0;
}
}  // namespace

Subcommand add_texts_command(CLI::App& app) {
  auto o = std::make_shared<TextsOptions>();
  CLI::App* sub = app.add_subcommand(
      "texts",
      "Check a translation of the participant texts (the config's participant_texts file): its "
      "keys and placeholders, and whether the screens can show every character. A file that "
      "is not a valid translation exits with status 2; characters no font has are listed "
      "(shown_as_written false) with status 0, and so are the texts written right to left");
  sub->add_option("file", o->file,
                  "Participant texts (.json), such as assets/participant_texts_en.json")
      ->required();
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {sub, [o] { return run_texts(*o); }};
}

}  // namespace mimi
