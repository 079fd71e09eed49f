// Seeded damage for bad-input tests: a good input (a config, a CSV, a datagram) made wrong in
// one to three places, the way a hand edit, a truncated copy or a noisy wire makes it wrong. A
// parser under test must take each one or refuse it with one clear line; never crash, hang or
// throw anything else.
#pragma once

#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cstdint>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <string_view>
#include <vector>

namespace mimi::testing {

// What people and wires put where a value was.
inline constexpr std::array<std::string_view, 24> kDamageTokens = {
    "\"", "{",     "}",        "[",   "]",       ",",     ":",    "-1",
    "0",  "1e309", "-1e309",   "NaN", "null",    "true",  "\"\"", "99999999999999999999",
    "-0", "1.5",   "\xff\xfe", "\n",  "\\u0000", "\"x\"", "[]",   "{}"};

// A uniform index below n (0 when n is 0).
inline std::size_t random_index(std::mt19937_64& rng, std::size_t n) {
  return n == 0 ? 0 : std::uniform_int_distribution<std::size_t>(0, n - 1)(rng);
}

inline std::string damaged(std::string text, std::mt19937_64& rng) {
  const int edits = 1 + static_cast<int>(random_index(rng, 3));
  for (int k = 0; k < edits; ++k) {
    const std::size_t at = random_index(rng, text.size() + 1);
    switch (random_index(rng, 6)) {
      case 0:  // one byte changed
        if (at < text.size()) text[at] = static_cast<char>(random_index(rng, 256));
        break;
      case 1:  // a span deleted
        text.erase(at, 1 + random_index(rng, 12));
        break;
      case 2:  // a token put in
        text.insert(at, kDamageTokens[random_index(rng, kDamageTokens.size())]);
        break;
      case 3:  // a token put in place of a span
        text.replace(at, 1 + random_index(rng, 6),
                     kDamageTokens[random_index(rng, kDamageTokens.size())]);
        break;
      case 4:  // a span repeated
        text.insert(at, text.substr(at, 1 + random_index(rng, 40)));
        break;
      default:  // cut short
        text.resize(at);
        break;
    }
  }
  return text;
}

// count damaged copies of text, the same ones for the same seed.
inline std::vector<std::string> damaged_copies(const std::string& text, int count,
                                               std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::string> out;
  for (int i = 0; i < count; ++i) out.push_back(damaged(text, rng));
  return out;
}

// A well-formed JSON document with one value made wrong: replaced by a value of another kind or
// size, removed, or joined by an unknown key. This reaches the checks behind the JSON parser.
inline nlohmann::json damaged_value(nlohmann::json doc, std::mt19937_64& rng) {
  const std::array<nlohmann::json, 16> values = {-1,
                                                 0,
                                                 1,
                                                 2.5,
                                                 -0.0,
                                                 1e308,
                                                 -1e308,
                                                 9223372036854775807LL,
                                                 "",
                                                 "x",
                                                 nullptr,
                                                 true,
                                                 nlohmann::json::array(),
                                                 nlohmann::json::object(),
                                                 {1, 2, 3},
                                                 {{"k", {1, "v"}}}};
  std::vector<nlohmann::json::json_pointer> places;  // every value, the document's root too
  const auto collect = [&](const auto& self, const nlohmann::json& j,
                           const nlohmann::json::json_pointer& at) -> void {
    places.push_back(at);
    if (j.is_object())
      for (const auto& [key, value] : j.items()) self(self, value, at / key);
    else if (j.is_array())
      for (std::size_t i = 0; i < j.size(); ++i) self(self, j[i], at / i);
  };
  collect(collect, doc, nlohmann::json::json_pointer());
  const nlohmann::json::json_pointer at = places[random_index(rng, places.size())];
  nlohmann::json& target = doc[at];
  switch (random_index(rng, 4)) {
    case 0:  // removed (the root is emptied)
      if (at.empty()) {
        target = nlohmann::json::object();
      } else {
        nlohmann::json& parent = doc[at.parent_pointer()];
        if (parent.is_object())
          parent.erase(at.back());
        else
          parent.erase(std::stoul(at.back()));
      }
      break;
    case 1:  // joined by a key nobody knows
      if (target.is_object())
        target["no_such_key"] = 1;
      else
        target = values[random_index(rng, values.size())];
      break;
    default:  // replaced
      target = values[random_index(rng, values.size())];
      break;
  }
  return doc;
}

inline std::vector<std::string> damaged_value_copies(const nlohmann::json& doc, int count,
                                                     std::uint64_t seed) {
  std::mt19937_64 rng(seed);
  std::vector<std::string> out;
  for (int i = 0; i < count; ++i) out.push_back(damaged_value(doc, rng).dump());
  return out;
}

// The verdict on one damaged input: taken, or refused with std::invalid_argument and one line.
// Anything else fails the test, naming the input.
template <class Parse>
bool taken_or_refused_in_one_line(const std::string& input, Parse&& parse) {
  try {
    parse(input);
    return true;
  } catch (const std::invalid_argument& e) {
    const std::string why = e.what();
    EXPECT_FALSE(why.empty()) << "input: " << input;
    const bool plain = std::none_of(why.begin(), why.end(),
                                    [](char c) { return static_cast<unsigned char>(c) < 0x20; });
    EXPECT_TRUE(plain) << "a line break or control byte in the error; input: " << input
                       << "\nerror: " << why;
    EXPECT_LE(why.size(), 400u) << "input: " << input << "\nerror: " << why;
  } catch (const std::exception& e) {
    ADD_FAILURE() << "not a bad-input error (" << e.what() << ") for input: " << input;
  }
  return false;
}

}  // namespace mimi::testing
