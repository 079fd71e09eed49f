// The JSON files people write by hand (configs, translations, parameter spaces), read strictly.
#include "engine/json_file.h"

#include <gtest/gtest.h>

#include <fstream>

#include "support/run_mimi.h"

namespace mimi {
namespace {

// The error reading text as a file gives, "" when it is read.
std::string error_of(const std::string& text) {
  const auto path = testing::scratch_dir("json_file") / "f.json";
  std::ofstream(path) << text;
  try {
    (void)read_json_file(path.string(), "a config");
    return "";
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
}

TEST(JsonFile, AKeyWrittenTwiceInOneObjectIsRefused) {
  EXPECT_NE(error_of(R"({"task": "cursor", "seed": 1, "task": "lander"})")
                .find("the key \"task\" is written twice in one object"),
            std::string::npos);
  EXPECT_NE(error_of(R"({"dims": [{"name": "a", "low": 0, "name": "b"}]})").find("\"name\""),
            std::string::npos);
  // The same key in different objects is what nesting is for.
  EXPECT_EQ(error_of(R"({"a": [{"x": 1}, {"x": 2}], "b": {"x": {"x": 1}}, "x": 0})"), "");
}

TEST(JsonFile, NotJsonNamesTheLine) {
  EXPECT_NE(error_of("{\n  \"task\": cursor\n}").find("not valid JSON at line 2"),
            std::string::npos);
}

}  // namespace
}  // namespace mimi
