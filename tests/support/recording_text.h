// A recording's content as text, less wall-clock times, for comparing two sessions exactly.
#pragma once

#include <sstream>
#include <string>

#include "engine/recorder.h"

namespace mimi::testing {

inline std::string vector_text(const Eigen::VectorXd& v) {
  std::ostringstream out;
  out.precision(17);
  for (int i = 0; i < v.size(); ++i) out << (i ? "," : "") << v[i];
  return out.str();
}

inline std::string recording_text(const std::string& path) {
  const Recorder r = Recorder::open(path);
  std::ostringstream out;
  out.precision(17);
  const SessionRecord s = r.session();
  out << "session " << s.task << " " << s.seed << " " << s.participant << " " << s.phase_order
      << " " << s.status << " " << s.config.dump() << " " << s.source.dump() << "\n";
  for (const BlockRecord& b : r.blocks()) {
    out << "block " << b.id << " " << b.phase << " " << b.phase_index << " ["
        << vector_text(b.params) << "] " << b.acquisition << " " << b.predicted_mean.value_or(-1)
        << " " << b.predicted_std.value_or(-1) << " " << b.mi.value_or(-1) << " "
        << b.mi_std.value_or(-1) << " " << b.true_reward.value_or(-1) << " "
        << b.optimizer_state.dump() << "\n";
    for (const EpisodeRecord& e : r.episodes(b.id, true)) {
      out << " episode " << e.index << " " << e.seed << " [" << vector_text(e.goal) << "] "
          << e.success << " " << e.true_reward << " " << e.length << " ["
          << vector_text(e.final_state) << "] " << e.source_state.dump() << "\n";
      for (const StepRecord& st : e.steps)
        out << "  " << st.t << " " << vector_text(st.state) << " " << vector_text(st.command) << " "
            << vector_text(st.action) << "\n";
    }
  }
  for (const QuestionnaireRecord& q : r.questionnaires()) {
    out << "questionnaire " << q.phase;
    for (int v : q.likert) out << " " << v;
    out << " " << q.text << "\n";
  }
  return out.str();
}

}  // namespace mimi::testing
