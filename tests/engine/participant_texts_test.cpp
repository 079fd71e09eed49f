#include "engine/participant_texts.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "engine/study_config.h"
#include "support/mutations.h"
#include "support/run_mimi.h"

namespace mimi {
namespace {

// The English texts with a few translated, as a lab's file would hold them.
nlohmann::json german() {
  nlohmann::json j = ParticipantTexts().to_json();
  j["block_done"] = "Block {block} von {blocks} geschafft";
  j["likert_1"] = "Ich hatte die Kontrolle";
  j["thanks_title"] = "Vielen Dank!";
  j["_language"] = "de";
  return j;
}

std::string parse_error(const nlohmann::json& j) {
  try {
    ParticipantTexts::parse(j);
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParticipantTexts, FillsPlaceholdersInTheStudysLanguage) {
  const ParticipantTexts english;
  EXPECT_TRUE(english.is_english());
  EXPECT_EQ(english("block_done", {{"block", "2"}, {"blocks", "5"}}), "Block 2 of 5 done");
  EXPECT_EQ(english("likert_1"), "I felt in control");
  const ParticipantTexts de = ParticipantTexts::parse(german());
  EXPECT_FALSE(de.is_english());
  EXPECT_EQ(de("block_done", {{"block", "2"}, {"blocks", "5"}}), "Block 2 von 5 geschafft");
  EXPECT_EQ(de("start_button"), "Start");  // left as it was
  EXPECT_EQ(ParticipantTexts::parse(de.to_json()), de);
  EXPECT_THROW(english("no_such_text"), std::logic_error);
}

TEST(ParticipantTexts, ATranslationThatDoesNotFitIsOneErrorNamingTheKey) {
  nlohmann::json j = german();
  j["block_done"] = "Block {block} geschafft";
  EXPECT_EQ(parse_error(j),
            "block_done: placeholders {block}, the English text has {block}, {blocks}");
  j = german();
  j["thanks_titel"] = "Danke";
  EXPECT_EQ(parse_error(j), "unknown text key 'thanks_titel'");
  j = german();
  j["likert_2"] = 2;
  EXPECT_EQ(parse_error(j), "likert_2: expected a string, got 2");
  j = german();
  j["get_ready"] = " ";
  EXPECT_EQ(parse_error(j), "get_ready: the text is empty (the English text is \"Get ready\")");
  j = german();
  j["get_ready"] = "Achtung\a";
  EXPECT_EQ(parse_error(j), "get_ready: the text holds a control character (only line breaks may)");
  j = german();
  j.erase("get_ready");
  EXPECT_EQ(parse_error(j), "no text for 'get_ready' (English: \"Get ready\")");
  EXPECT_NE(parse_error("texts.json").find("expected an object"), std::string::npos);
}

// Translations made (and recordings kept) before a key was added still load: the key shows in
// English and is named as untranslated. Any other missing key is still an error.
TEST(ParticipantTexts, AKeyAddedLaterMayBeMissingAndShowsInEnglish) {
  nlohmann::json j = german();
  for (const auto& key : ParticipantTexts::kKeysAddedLater) j.erase(key);
  const ParticipantTexts older = ParticipantTexts::parse(j);
  EXPECT_EQ(older("paused_title"), "Paused");
  EXPECT_EQ(older("block_done", {{"block", "2"}, {"blocks", "5"}}), "Block 2 von 5 geschafft");
  EXPECT_EQ(older.untranslated(),
            (std::vector<std::string>{"paused_camera_text", "paused_close_text", "paused_text",
                                      "paused_title", "rest_text", "rest_title", "rest_wait"}));
  // What a recording keeps has every key: read again, nothing is missing.
  EXPECT_TRUE(ParticipantTexts::parse(older.to_json()).untranslated().empty());
  EXPECT_TRUE(ParticipantTexts::parse(german()).untranslated().empty());
}

TEST(ParticipantTexts, TheAssetListsEveryKeyInEnglish) {
  std::ifstream in(std::string(MIMI_SOURCE_DIR) + "/assets/participant_texts_en.json");
  EXPECT_TRUE(ParticipantTexts::parse(nlohmann::json::parse(in)).is_english());
}

TEST(ParticipantTexts, AStudyConfigNamesItsFileOrHoldsTheTexts) {
  const auto dir = testing::scratch_dir("participant_texts");
  std::ofstream(dir / "texts_de.json") << german().dump();
  std::ofstream(dir / "study.json")
      << R"({"task": "cursor", "participant_texts": "texts_de.json"})";
  const StudyConfig from_file = load_study_config((dir / "study.json").string());
  EXPECT_EQ(from_file.texts("thanks_title"), "Vielen Dank!");
  // The recording keeps the texts themselves, so a resume needs no file.
  const nlohmann::json stored = to_json(from_file);
  ASSERT_TRUE(stored.contains("participant_texts"));
  EXPECT_EQ(parse_study_config(stored, "recording").texts, from_file.texts);
  EXPECT_FALSE(to_json(default_study_config("cursor")).contains("participant_texts"));

  const auto error = [&](const std::string& config) {
    std::ofstream(dir / "bad.json") << config;
    try {
      load_study_config((dir / "bad.json").string());
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(error(R"({"participant_texts": "missing.json"})"),
            (dir / "bad.json").string() + ": participant_texts: cannot read " +
                (dir / "missing.json").string());
  EXPECT_EQ(error(R"({"participant_texts": ""})"),
            (dir / "bad.json").string() +
                ": participant_texts: an empty file name (leave the key out for English)");
  std::filesystem::create_directories(dir / "texts");  // a folder: once an internal error
  EXPECT_EQ(
      error(R"({"participant_texts": "texts"})"),
      (dir / "bad.json").string() + ": participant_texts: cannot read " + (dir / "texts").string());
  std::ofstream(dir / "broken.json") << "{\"likert_1\": ";
  EXPECT_NE(error(R"({"participant_texts": "broken.json"})")
                .find((dir / "broken.json").string() + ": not valid JSON"),
            std::string::npos);
  EXPECT_EQ(
      error(R"({"participant_texts": {"thanks_title": 1}})"),
      (dir / "bad.json").string() + ": participant_texts: thanks_title: expected a string, got 1");
}

// A lab's translation damaged by hand: taken, and then every text fills its placeholders, or one
// line naming the key or the file.
TEST(ParticipantTexts, DamagedTranslationsAreTakenOrRefusedInOneLine) {
  const auto dir = testing::scratch_dir("texts_damaged");
  const std::string path = (dir / "texts_de.json").string();
  const std::string good = german().dump(1);
  std::vector<std::string> inputs = testing::damaged_copies(good, 200, 31);
  for (std::string& text : testing::damaged_value_copies(german(), 200, 32))
    inputs.push_back(std::move(text));
  int taken = 0;
  for (const std::string& text : inputs) {
    std::ofstream(path, std::ios::binary | std::ios::trunc) << text;
    taken += testing::taken_or_refused_in_one_line(text, [&](const std::string&) {
      const ParticipantTexts t = ParticipantTexts::load(path);
      EXPECT_EQ(ParticipantTexts::parse(t.to_json()), t);
      EXPECT_FALSE(t("block_done", {{"block", "2"}, {"blocks", "5"}}).empty());
    });
  }
  EXPECT_GT(taken, 20);
}

}  // namespace
}  // namespace mimi
