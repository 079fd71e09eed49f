// The questionnaire after each phase (DESIGN.md): four 7-point Likert items and an open question.
#pragma once

#include <array>
#include <string>

namespace mimi {

inline constexpr std::array<const char*, 4> kLikertItems = {
    "I felt in control",
    "The system responded to my input in the way that I expected",
    "The system improved over time",
    "I improved at using the system over time",
};
inline constexpr const char* kStrategyQuestion = "Please describe your command strategy";

struct QuestionnaireAnswers {
  std::array<int, 4> likert{4, 4, 4, 4};  // 1..7
  std::string strategy;
};

}  // namespace mimi
