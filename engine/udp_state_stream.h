// The session streamed out to another program over UDP, one JSON object a datagram: a BCI
// decoder that recalibrates on the target, an EEG or eye-tracking recorder that needs markers to
// line its data up with the task's. Sent from the runner's thread as things happen:
//   {"kind": "stage", "stage": "episode", "phase": "A", "block": 3, "phase_block": 1,
//    "episode": 12, "unix": ...}                            at every change of stage and episode
//   {"kind": "block", "block": 3, "phase": "A", "params": [...], "mi": null}
//                                                          when a block opens, and when scored
//   {"kind": "step", "block": 3, "episode": 12, "t": 0, "wall_time": ..., "state": [...],
//    "command": [...], "action": [...], "next_state": [...], "goal": [...], "done": false,
//    "success": false}                                      after every step
//   {"kind": "episode", "block": 3, "episode": 12, "length": 41, "success": true,
//    "true_reward": -0.081}                                 when an episode ends
// Blocks and episodes are numbered from 1 in the session's order, as the dashboard, the replay
// viewer and the recording's block ids number them; a stage's episode is the one running or next.
// A step's state, command and action are the recording's, exactly (state: the one the step was
// taken from); next_state is where it led.
#pragma once

#include <atomic>
#include <nlohmann/json.hpp>
#include <string>

#include "engine/study_session.h"
#include "engine/udp_sender.h"

namespace mimi {

class UdpStateStream {
 public:
  // Sends to "ip:port". Throws std::runtime_error naming it when it is not an address and port.
  explicit UdpStateStream(const std::string& to);

  // Chains itself after the session's on_progress, on_block and on_step: set those first.
  void attach(StudySession& session);

  const std::string& address() const { return address_; }
  long sent() const { return sent_; }      // datagrams sent
  long failed() const { return failed_; }  // datagrams the network refused (none is retried)

 private:
  void send(const nlohmann::json& message);

  std::string address_;
  UdpSender sender_;
  std::atomic<long> sent_{0}, failed_{0};
  SessionProgress progress_;  // the latest, on the runner's thread
  bool progressed_ = false;   // progress_ has been reported
};

}  // namespace mimi
