#include <gtest/gtest.h>

#include <nlohmann/json.hpp>
#include <numbers>

#include "optimizer/param_space.h"
#include "support/mutations.h"

namespace mimi {
namespace {

std::string parse_error(const std::string& text) {
  try {
    param_space_from_json(nlohmann::json::parse(text));
  } catch (const std::invalid_argument& e) {
    return e.what();
  }
  return "";
}

TEST(ParamSpaceJson, ParsesTheIssueExample) {
  const ParamSpace s = param_space_from_json(nlohmann::json::parse(
      R"({"dims": [{"name": "theta", "low": 0, "high": 6.283185307179586, "periodic": true},
                   {"name": "w", "low": -1, "high": 1}]})"));
  ASSERT_EQ(s.size(), 2);
  EXPECT_EQ(s.dims[0].name, "theta");
  EXPECT_EQ(s.dims[0].high, 2 * std::numbers::pi);
  EXPECT_TRUE(s.dims[0].periodic);
  EXPECT_FALSE(s.dims[1].periodic);  // "periodic" may be left out
  const ParamSpace back = param_space_from_json(param_space_to_json(s));
  EXPECT_EQ(back.dims[1].low, -1.0);
  EXPECT_EQ(back.dims[0].periodic, true);
}

TEST(ParamSpaceJson, ErrorsNameTheField) {
  EXPECT_NE(parse_error(R"({})").find("'dims'"), std::string::npos);
  EXPECT_NE(parse_error(R"({"dims": []})").find("non-empty"), std::string::npos);
  EXPECT_NE(
      parse_error(R"({"dims": [{"name": "a", "low": 0}]})").find("dims[0]: missing field 'high'"),
      std::string::npos);
  EXPECT_NE(parse_error(R"({"dims": [{"name": "a", "low": 0, "high": 1},
                                     {"name": "b", "low": "x", "high": 1}]})")
                .find("dims[1].low"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"dims": [{"name": "a", "low": 1, "high": 1}]})").find("low < high"),
            std::string::npos);
  EXPECT_NE(
      parse_error(R"({"dims": [{"name": "a", "low": -1e308, "high": 1e308}]})").find("too large"),
      std::string::npos);
  EXPECT_NE(parse_error(R"({"dims": [{"name": "a", "low": 0, "high": 1, "periodic": 1}]})")
                .find("dims[0].periodic"),
            std::string::npos);
  EXPECT_NE(parse_error(R"({"dims": [{"name": "a", "low": 0, "high": 1},
                                     {"name": "a", "low": 0, "high": 2}]})")
                .find("repeated"),
            std::string::npos);
}

// `mimi propose --space` files damaged by hand: a space that works, or one line naming the field.
TEST(ParamSpaceJson, DamagedSpacesAreTakenOrRefusedInOneLine) {
  const nlohmann::json good = nlohmann::json::parse(
      R"({"dims": [{"name": "theta", "low": 0, "high": 6.283185307179586, "periodic": true},
                   {"name": "w", "low": -1, "high": 1}]})");
  std::vector<std::string> inputs = testing::damaged_copies(good.dump(), 300, 41);
  for (std::string& text : testing::damaged_value_copies(good, 300, 42))
    inputs.push_back(std::move(text));
  int taken = 0;
  for (const std::string& text : inputs) {
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, false);
    if (j.is_discarded()) continue;  // not JSON: the CLI's reader refuses it before this
    taken += testing::taken_or_refused_in_one_line(text, [&](const std::string&) {
      const ParamSpace s = param_space_from_json(j);
      const Eigen::VectorXd middle = s.from_unit(Eigen::VectorXd::Constant(s.size(), 0.5));
      EXPECT_TRUE(middle.allFinite()) << text;
      EXPECT_TRUE(s.contains(s.canonical(middle))) << text;
    });
  }
  EXPECT_GT(taken, 20);
}

}  // namespace
}  // namespace mimi
