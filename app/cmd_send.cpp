// mimi send: a recording's commands streamed over UDP, a datagram a step at the study's step
// period, as a decoder sends them. It tries a lab's set-up for `mimi study --device udp` (the
// address, the rate, a firewall) without the decoder, and replays a participant's commands into
// any program that reads the stream.
#include <spdlog/fmt/fmt.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <cstring>
#include <memory>
#include <optional>
#include <thread>
#include <vector>

#include "app/cli_util.h"
#include "app/commands.h"
#include "app/episode_replay.h"
#include "engine/udp_address.h"
#include "engine/udp_command_stream.h"
#include "engine/udp_sender.h"

namespace mimi {

namespace {
struct SendOptions {
  std::string recording, to = "127.0.0.1:9870", episodes;
  double period_ms = -1;  // -1: the recording's step period
  bool json = false;
};

// The text of a command that parse_command_datagram reads back exactly.
std::string datagram_text(const Eigen::VectorXd& command) {
  std::string text;
  for (Eigen::Index i = 0; i < command.size(); ++i)
    text += fmt::format("{}{}", i ? " " : "", command[i]);  // fmt's shortest round-trip form
  return text;
}

int run_send(const SendOptions& o) {
  const std::optional<UdpAddress> to = parse_udp_address(o.to);
  if (!to)
    throw UsageError("--to " + o.to + ": not an IPv4 address, or address:port (such as " +
                     "127.0.0.1:9870)");
  const ReplayIndex index = load_replay_index(o.recording);
  const int count = static_cast<int>(index.items.size());
  if (count == 0) throw UsageError(o.recording + " has no recorded episodes to send");
  std::vector<int> numbers;
  if (o.episodes.empty())
    for (int n = 1; n <= count; ++n) numbers.push_back(n);
  else
    numbers = parse_episode_list(o.episodes, count);
  const double period_ms = o.period_ms >= 0 ? o.period_ms : index.step_period_ms;

  const UdpSender sender(socket_address(*to, UdpStreamSettings().port));
  const std::string& where = sender.address();

  spdlog::info("sending the commands of {} episode(s) of {} to UDP {}, one every {} ms",
               numbers.size(), o.recording, where, period_ms);
  Recorder recorder = Recorder::open_to_read(o.recording);
  const auto period = std::chrono::duration<double, std::milli>(period_ms);
  const auto start = std::chrono::steady_clock::now();
  long sent = 0;
  nlohmann::json damaged = nlohmann::json::array();
  for (int n : numbers) {
    const ReplayItem& item = index.items[n - 1];
    EpisodeRecord episode;
    try {
      episode = recorder.episode(item.episode.id, true);
    } catch (const std::invalid_argument& e) {
      // A damaged row is said and its episode skipped, as the replay does; the others are sent.
      spdlog::warn("episode {} of {} cannot be sent: {}", n, count, e.what());
      damaged.push_back({{"episode", n}, {"why", e.what()}});
      continue;
    }
    for (const StepRecord& step : episode.steps) {
      std::this_thread::sleep_until(
          start + std::chrono::duration_cast<std::chrono::steady_clock::duration>(sent * period));
      if (const int error = sender.send(datagram_text(step.command), true))
        throw UsageError("--to " + where + ": cannot send there: " + std::strerror(error));
      ++sent;
    }
    spdlog::info("episode {} of {}: {} commands sent", n, count, episode.steps.size());
  }
  const double seconds =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  print_report({{"to", where},
                {"episodes", numbers.size() - damaged.size()},
                {"damaged_episodes", damaged},
                {"datagrams", sent},
                {"period_ms", period_ms},
                {"seconds", seconds}},
               o.json);
  return 0;
}
}  // namespace

Subcommand add_send_command(CLI::App& app) {
  auto o = std::make_shared<SendOptions>();
  CLI::App* sub = app.add_subcommand(
      "send", "Stream a recording's commands over UDP, as a decoder would (for --device udp)");
  sub->add_option("recording", o->recording, "Recording (.sqlite)")->required();
  sub->add_option("--to", o->to, "Address[:port] to send to (default 127.0.0.1:9870)");
  sub->add_option("--episodes", o->episodes, "Episode numbers, e.g. 1,4,7-9 (default all)");
  sub->add_option("--period-ms", o->period_ms,
                  "Time between two commands (default: the recording's step period; 0: at once)")
      ->check(finite_range(0.0, 60000.0));
  sub->add_flag("--json", o->json, "Print one JSON object on stdout");
  return {sub, [o] { return run_send(*o); }};
}

}  // namespace mimi
