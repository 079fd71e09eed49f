#include "engine/udp_state_stream.h"

#include <spdlog/spdlog.h>

#include <chrono>
#include <cstring>
#include <stdexcept>

#include "engine/udp_address.h"

namespace mimi {

namespace {
nlohmann::json numbers(const Eigen::VectorXd& v) {
  return std::vector<double>(v.data(), v.data() + v.size());
}

double unix_now() {
  return std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
}

sockaddr_in destination(const std::string& to) {
  const std::optional<UdpAddress> where = parse_udp_address(to);
  if (!where || where->port == 0)
    throw std::runtime_error("cannot stream the session to '" + to +
                             "': not an IPv4 address and port (such as 127.0.0.1:9871)");
  return socket_address(*where);
}
}  // namespace

UdpStateStream::UdpStateStream(const std::string& to) : address_(to), sender_(destination(to)) {}

void UdpStateStream::send(const nlohmann::json& message) {
  // Not waiting: a full send buffer costs a datagram, never a step.
  if (const int error = sender_.send(message.dump(), false); error == 0) {
    ++sent_;
  } else if (failed_++ == 0) {
    spdlog::warn(
        "UDP {}: cannot send the session's state: {} (the session goes on; the "
        "dashboard counts what is lost)",
        address_, std::strerror(error));
  }
}

void UdpStateStream::attach(StudySession& session) {
  session.on_progress = [this, next = session.on_progress](const SessionProgress& p) {
    if (next) next(p);
    const bool changed = p.stage != progress_.stage || p.block != progress_.block ||
                         p.episodes_done != progress_.episodes_done || !progressed_;
    progress_ = p;
    progressed_ = true;
    if (!changed) return;
    send({{"kind", "stage"},
          {"stage", stage_name(p.stage)},
          {"phase", p.phase},
          {"block", p.block + 1},
          {"phase_block", p.phase_block + 1},
          {"episode", p.episodes_done + 1},
          {"unix", unix_now()}});
  };
  session.on_block = [this, next = session.on_block](const BlockRecord& b) {
    if (next) next(b);
    send({{"kind", "block"},
          {"block", b.id},
          {"phase", b.phase},
          {"params", numbers(b.params)},
          {"mi", b.mi ? nlohmann::json(*b.mi) : nlohmann::json()}});
  };
  session.on_step = [this, next = session.on_step](const Task& task, const StepRecord& s) {
    if (next) next(task, s);
    send({{"kind", "step"},
          {"block", progress_.block + 1},
          {"episode", progress_.episodes_done + 1},
          {"t", s.t},
          {"wall_time", s.wall_time},
          {"state", numbers(s.state)},
          {"command", numbers(s.command)},
          {"action", numbers(s.action)},
          {"next_state", numbers(task.state())},
          {"goal", numbers(task.goal())},
          {"done", task.done()},
          {"success", task.success()}});
    if (task.done())
      send({{"kind", "episode"},
            {"block", progress_.block + 1},
            {"episode", progress_.episodes_done + 1},
            {"length", task.steps()},
            {"success", task.success()},
            {"true_reward", task.true_reward()}});
  };
}

}  // namespace mimi
