// mimi texts: a translation of the participant texts checked before a session, against the fonts
// the study app loads for it.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>

#include "support/run_mimi.h"

namespace mimi {
namespace {

using testing::CommandResult;
using testing::run_mimi;
using testing::scratch_dir;

const std::string kEnglish = std::string(MIMI_SOURCE_DIR) + "/assets/participant_texts_en.json";

nlohmann::json english() {
  std::ifstream in(kEnglish);
  return nlohmann::json::parse(in);
}

TEST(TextsCli, TheEnglishTextsAreShownAsWritten) {
  const CommandResult r = run_mimi("texts " + kEnglish + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["texts"], 47);
  EXPECT_TRUE(report["untranslated"].empty());
  EXPECT_EQ(report["english"], true);
  EXPECT_EQ(report["shown_as_written"], true);
  EXPECT_EQ(report["fallback_font"], "");  // Latin-1 alone: the fallback is not loaded
  EXPECT_TRUE(report["missing"].empty());
}

TEST(TextsCli, ATranslationsCharactersAreCheckedAgainstTheFonts) {
  const char* wqy = "/usr/share/fonts/truetype/wqy/wqy-microhei.ttc";
  ASSERT_TRUE(std::filesystem::exists(wqy)) << "fonts-wqy-microhei is missing: run scripts/setup";
  const auto dir = scratch_dir("texts_cli");
  nlohmann::json texts = english();
  texts["thanks_title"] = "谢谢您的参与！";           // Chinese
  texts["thanks_text"] = "감사합니다. ありがとう。";  // Korean, Japanese kana
  texts["get_ready"] = "Готовы? Łódź";                // Cyrillic, Latin Extended-A
  texts["block_done"] = "ሀ 👍 {block}/{blocks}";       // Ethiopic: in no font; beyond U+FFFF
  texts["stopped_text"] = "שלום {recording}";         // Hebrew: right to left
  texts["practice_title"] = "تمرين";                  // Arabic: joined, from DejaVu Sans
  std::ofstream(dir / "texts.json") << texts.dump();
  const CommandResult r = run_mimi("texts " + (dir / "texts.json").string() + " --json");
  ASSERT_EQ(r.status, 0) << r.err;
  const nlohmann::json report = nlohmann::json::parse(r.out);
  EXPECT_EQ(report["english"], false);
  EXPECT_EQ(report["fallback_font"], wqy);
  EXPECT_EQ(report["missing"], nlohmann::json({{"block_done", "U+1200 U+1F44D"}}));
  EXPECT_EQ(report["right_to_left"], nlohmann::json({"practice_title", "stopped_text"}));
  EXPECT_EQ(report["shown_as_written"], false);  // for the Ethiopic alone
  EXPECT_NE(r.err.find("participant text 'block_done' has characters the font cannot show "
                       "(U+1200 U+1F44D): they show as '?'"),
            std::string::npos)
      << r.err;
  EXPECT_EQ(testing::count_lines(r.err), 1) << r.err;
  EXPECT_TRUE(report["untranslated"].empty());

  // A translation made before the pause screen's texts existed: they show in English, named.
  nlohmann::json older_texts = texts;
  older_texts.erase("paused_title");
  std::ofstream(dir / "older.json") << older_texts.dump();
  const CommandResult older = run_mimi("texts " + (dir / "older.json").string() + " --json");
  ASSERT_EQ(older.status, 0) << older.err;
  EXPECT_EQ(nlohmann::json::parse(older.out)["untranslated"], nlohmann::json({"paused_title"}));
  EXPECT_NE(older.err.find("participant text 'paused_title' is not in"), std::string::npos)
      << older.err;

  // Without it, the translation shows as written: right to left is drawn right to left.
  texts["block_done"] = "Block {block}/{blocks}";
  std::ofstream(dir / "texts.json") << texts.dump();
  const CommandResult fixed = run_mimi("texts " + (dir / "texts.json").string() + " --json");
  ASSERT_EQ(fixed.status, 0) << fixed.err;
  EXPECT_EQ(nlohmann::json::parse(fixed.out)["shown_as_written"], true) << fixed.out;
  EXPECT_EQ(fixed.err, "");
}

// Hebrew, Arabic, Greek and Cyrillic are in DejaVu Sans: the CJK fallback (about 15 MB) is not
// loaded for them, and one Chinese character is enough to load it.
TEST(TextsCli, TheFallbackFontIsLoadedOnlyForWhatDejaVuSansLacks) {
  ASSERT_TRUE(std::filesystem::exists("/usr/share/fonts/truetype/dejavu/DejaVuSans.ttf"))
      << "fonts-dejavu-core is missing: run scripts/setup";
  const auto dir = scratch_dir("texts_cli_fallback");
  nlohmann::json texts = english();
  texts["thanks_title"] = "שלום ומרחבא";                  // Hebrew
  texts["thanks_text"] = "شكرا لكم. Ευχαριστώ. Спасибо";  // Arabic, Greek, Cyrillic
  std::ofstream(dir / "texts.json") << texts.dump();
  const auto report = [&] {
    const CommandResult r = run_mimi("texts " + (dir / "texts.json").string() + " --json");
    EXPECT_EQ(r.status, 0) << r.err;
    return nlohmann::json::parse(r.out);
  };
  const nlohmann::json without = report();
  EXPECT_EQ(without["fallback_font"], "") << without;
  EXPECT_EQ(without["shown_as_written"], true) << without;
  texts["get_ready"] = "準備";
  std::ofstream(dir / "texts.json") << texts.dump();
  EXPECT_EQ(report()["fallback_font"], "/usr/share/fonts/truetype/wqy/wqy-microhei.ttc");
}

TEST(TextsCli, BadInputIsOneLineAndStatusTwo) {
  const auto dir = scratch_dir("texts_cli_bad");
  const auto write = [&](const std::string& name, const std::string& bytes) {
    std::ofstream(dir / name, std::ios::binary) << bytes;
    return (dir / name).string();
  };
  nlohmann::json unknown = english(), missing = english(), placeholder = english();
  unknown["thanks_titel"] = "Danke";
  missing.erase("likert_1");
  placeholder["block_done"] = "Block {block} fertig";
  for (const auto& [args, says] : std::vector<std::pair<std::string, std::string>>{
           {"texts " + (dir / "missing.json").string(), "cannot read"},
           {"texts " + dir.string(), "a folder"},
           {"texts " + write("broken.json", "{\"likert_1\": "), "not valid JSON"},
           {"texts " + write("latin1.json", "{\"thanks_title\": \"tr\xe8s\"}"), "UTF-8"},
           {"texts " + write("array.json", "[1, 2]"), "array.json"},
           {"texts " + write("unknown.json", unknown.dump()), "thanks_titel"},
           {"texts " + write("short.json", missing.dump()), "likert_1"},
           {"texts " + write("placeholder.json", placeholder.dump()), "block_done"},
           {"texts", "file is required"}}) {
    const CommandResult r = run_mimi(args);
    EXPECT_EQ(r.status, 2) << args << ": " << r.err;
    EXPECT_EQ(testing::count_lines(r.err), 1) << args << ": " << r.err;
    EXPECT_NE(r.err.find(says), std::string::npos) << args << ": " << r.err;
    EXPECT_TRUE(r.out.empty()) << args;
  }
}

}  // namespace
}  // namespace mimi
