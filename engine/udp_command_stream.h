// Commands streamed by another program over UDP: a BCI decoder, an eye tracker, a lab's own
// script. Each datagram carries one command: its numbers as text, separated by spaces or commas
// ("0.31 -0.82"), or a JSON array ("[0.31, -0.82]"). The newest command holds until the next one
// comes, as the mouse's does between two steps; each step records which datagram it used and when
// that came ({"datagram": N, "received_at": Unix seconds}, N from 1), so an analysis can tell a
// fresh command from a held one and measure the command's age (the step's wall_time minus it).
// A datagram that is not a command of the task's size is ignored and counted, never applied.
// Two programs streaming at once (a decoder left running) are told apart by their ports and
// reported, since their commands interleave. On a shared network, `from` names the one sender to
// take commands from; datagrams from anyone else are ignored and counted apart.
#pragma once

#include <atomic>
#include <chrono>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>

#include "engine/command_source.h"
#include "engine/udp_address.h"

namespace mimi {

struct UdpStreamSettings {
  std::string host = "127.0.0.1";  // the address to listen on; 0.0.0.0 takes the lab's network
  int port = 9870;                 // 0: any free port (tests)
  std::string from;                // "ip" or "ip:port": the only sender taken; empty: any

  // {"udp_host", "udp_port", "udp_from"}: stored in the session's source description, for resuming.
  nlohmann::json to_json() const;
  static UdpStreamSettings from_json(const nlohmann::json& source);
};

// A value larger than this is a decoder's bug or a damaged datagram, not a command: the estimator
// works in float, where 1e308 is Inf.
inline constexpr double kLargestCommandValue = 1e6;

// The numbers of one datagram, or nullopt when it is not dim finite decimal numbers of at most
// kLargestCommandValue in magnitude.
std::optional<Eigen::VectorXd> parse_command_datagram(const std::string& text, int dim);

struct UdpStreamStatus {
  long received = 0;           // datagrams applied as commands
  long beyond_unit = 0;        // of them, with a value outside [-1, 1] (the lander's range)
  long ignored = 0;            // datagrams that were not a command
  std::string first_problem;   // why the first ignored one was, with its text (shortened)
  std::string last_problem;    // and the latest
  long foreign = 0;            // datagrams from a sender other than settings.from
  std::string foreign_sender;  // "ip:port" of the latest
  std::string sender;          // "ip:port" of the latest command's sender
  long interleaved = 0;        // commands from a sender that came back after another
  std::string interleaving;    // the two senders of the latest such, "ip:port and ip:port"
  double seconds_since_interleaved = -1;  // since the latest such; -1 before the first
  double seconds_since_last = -1;         // since the latest applied command; -1 before the first
  double per_second = 0;                  // commands a second, over the last whole second or two
};

class UdpCommandStream {
 public:
  // Listens on settings' address and feeds every command of size dim into feed from its own
  // thread. Throws std::runtime_error naming the address when it cannot listen there, or the
  // sender when settings.from is not one.
  UdpCommandStream(const UdpStreamSettings& settings, int dim, LatestCommandSource& feed);
  ~UdpCommandStream();  // stops the thread
  UdpCommandStream(const UdpCommandStream&) = delete;
  UdpCommandStream& operator=(const UdpCommandStream&) = delete;

  int port() const { return port_; }  // the port listened on (what port 0 became)
  std::string address() const;        // "127.0.0.1:9870"
  const std::string& only_from() const { return only_from_text_; }  // settings.from
  UdpStreamStatus status() const;

 private:
  void receive_loop();

  using Clock = std::chrono::steady_clock;
  std::string host_;
  int port_ = 0;
  std::optional<UdpAddress> only_from_;  // its port 0: any port of that machine
  std::string only_from_text_;
  int dim_;
  int socket_ = -1;
  LatestCommandSource& feed_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  UdpStreamStatus status_;
  Clock::time_point last_at_;
  std::string previous_sender_;  // the sender before the latest one, and its last command's time
  Clock::time_point previous_at_;
  Clock::time_point interleaved_at_;
  Clock::time_point window_start_;  // of the count behind per_second
  long window_count_ = 0;
  std::thread thread_;
};

}  // namespace mimi
