#include "engine/udp_command_stream.h"

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <spdlog/fmt/fmt.h>
#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace mimi {

nlohmann::json UdpStreamSettings::to_json() const {
  return {{"udp_host", host}, {"udp_port", port}, {"udp_from", from}};
}

UdpStreamSettings UdpStreamSettings::from_json(const nlohmann::json& source) {
  UdpStreamSettings s;
  s.host = source.value("udp_host", s.host);
  s.port = source.value("udp_port", s.port);
  s.from = source.value("udp_from", s.from);
  return s;
}

std::optional<Eigen::VectorXd> parse_command_datagram(const std::string& text, int dim) {
  std::vector<double> values;
  const std::size_t first = text.find_first_not_of(" \t\r\n");
  if (first != std::string::npos && text[first] == '[') {
    const nlohmann::json j = nlohmann::json::parse(text, nullptr, /*allow_exceptions=*/false);
    if (!j.is_array()) return std::nullopt;
    for (const nlohmann::json& v : j) {
      if (!v.is_number()) return std::nullopt;
      values.push_back(v.get<double>());
    }
  } else {
    const char* p = text.c_str();
    const char* end = p + text.size();
    while (true) {
      while (p < end && std::strchr(" \t\r\n,", *p) && *p) ++p;
      if (p >= end) break;
      // Decimal numbers only: strtod would also read hex ("0x1"), "inf" and "nan".
      const char* token_end = p;
      while (token_end < end && *token_end && std::strchr("0123456789+-.eE", *token_end))
        ++token_end;
      char* next = nullptr;
      const double v = std::strtod(p, &next);
      if (next == p || next != token_end || (next < end && !std::strchr(" \t\r\n,", *next)))
        return std::nullopt;
      values.push_back(v);
      p = next;
    }
  }
  if (static_cast<int>(values.size()) != dim) return std::nullopt;
  const Eigen::VectorXd command = Eigen::Map<const Eigen::VectorXd>(values.data(), dim);
  if (!command.allFinite() || command.cwiseAbs().maxCoeff() > kLargestCommandValue)
    return std::nullopt;
  return command;
}

namespace {
// A datagram's text for a message: one line, at most 40 characters.
std::string shown(const std::string& text) {
  std::string s = text.substr(0, text.find_last_not_of(" \t\r\n") + 1);
  for (char& c : s)
    if (static_cast<unsigned char>(c) < 0x20) c = ' ';
  return s.size() > 40 ? s.substr(0, 40) + "..." : s;
}
}  // namespace

UdpCommandStream::UdpCommandStream(const UdpStreamSettings& settings, int dim,
                                   LatestCommandSource& feed)
    : host_(settings.host), dim_(dim), feed_(feed) {
  const std::string where = settings.host + ":" + std::to_string(settings.port);
  if (!settings.from.empty()) {
    only_from_ = parse_udp_address(settings.from);
    if (!only_from_)
      throw std::runtime_error("cannot take commands from '" + settings.from +
                               "' alone: not an IPv4 address, or address and port (such as "
                               "10.0.0.5 or 10.0.0.5:5005)");
    only_from_text_ = settings.from;
  }
  sockaddr_in addr{};
  addr.sin_family = AF_INET;
  addr.sin_port = htons(static_cast<std::uint16_t>(settings.port));
  if (settings.port < 0 || settings.port > 65535 ||
      inet_pton(AF_INET, settings.host.c_str(), &addr.sin_addr) != 1)
    throw std::runtime_error("cannot listen for commands on " + where +
                             ": not an IPv4 address and port (such as 127.0.0.1:9870)");
  socket_ = ::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0);
  if (socket_ < 0 || ::bind(socket_, reinterpret_cast<sockaddr*>(&addr), sizeof addr) != 0) {
    const std::string why = std::strerror(errno);
    if (socket_ >= 0) ::close(socket_);
    throw std::runtime_error("cannot listen for commands on " + where + ": " + why);
  }
  socklen_t len = sizeof addr;
  ::getsockname(socket_, reinterpret_cast<sockaddr*>(&addr), &len);
  port_ = ntohs(addr.sin_port);
  thread_ = std::thread([this] { receive_loop(); });
}

UdpCommandStream::~UdpCommandStream() {
  stop_ = true;
  thread_.join();
  ::close(socket_);
}

std::string UdpCommandStream::address() const {
  return host_ + ":" + std::to_string(port_);
}

UdpStreamStatus UdpCommandStream::status() const {
  std::lock_guard lock(mutex_);
  UdpStreamStatus s = status_;
  const Clock::time_point now = Clock::now();
  if (s.received > 0) s.seconds_since_last = std::chrono::duration<double>(now - last_at_).count();
  if (s.interleaved > 0)
    s.seconds_since_interleaved = std::chrono::duration<double>(now - interleaved_at_).count();
  if (now - window_start_ > std::chrono::seconds(2)) s.per_second = 0;  // the stream went quiet
  return s;
}

void UdpCommandStream::receive_loop() {
  std::vector<char> buffer(4096);
  pollfd fd{socket_, POLLIN, 0};
  while (!stop_) {
    if (::poll(&fd, 1, 50) <= 0) continue;  // wakes up to see stop_ (and after EINTR)
    sockaddr_in from{};
    socklen_t from_len = sizeof from;
    const ssize_t n = ::recvfrom(socket_, buffer.data(), buffer.size(), MSG_TRUNC,
                                 reinterpret_cast<sockaddr*>(&from), &from_len);
    if (n < 0) continue;
    const std::string sender = address_text(from);
    const bool foreign =
        only_from_ && (from.sin_addr.s_addr != only_from_->ip ||
                       (only_from_->port && ntohs(from.sin_port) != only_from_->port));
    const bool too_long = static_cast<std::size_t>(n) > buffer.size();
    const std::string text(buffer.data(), std::min(buffer.size(), static_cast<std::size_t>(n)));
    const std::optional<Eigen::VectorXd> command =
        too_long || foreign ? std::nullopt : parse_command_datagram(text, dim_);
    std::lock_guard lock(mutex_);
    if (foreign) {
      ++status_.foreign;
      status_.foreign_sender = sender;
      continue;
    }
    if (!command) {
      status_.last_problem =
          too_long ? fmt::format("a datagram over {} bytes is not a command", buffer.size())
                   : fmt::format("'{}' is not {} decimal numbers of at most 1e6", shown(text),
                                 dim_);  // kLargestCommandValue
      if (++status_.ignored == 1) status_.first_problem = status_.last_problem;
      continue;
    }
    const Clock::time_point now = Clock::now();
    if (sender != status_.sender) {
      // A sender may change its port (a restart, or a socket per datagram as a shell's
      // /dev/udp), but one that comes back after another within a second means two programs
      // stream at once and their commands interleave.
      if (sender == previous_sender_ && now - previous_at_ < std::chrono::seconds(1)) {
        ++status_.interleaved;
        status_.interleaving = previous_sender_ + " and " + status_.sender;
        interleaved_at_ = now;
      }
      previous_sender_ = status_.sender;
      previous_at_ = last_at_;
      status_.sender = sender;
    }
    ++status_.received;
    if (command->cwiseAbs().maxCoeff() > 1.0) ++status_.beyond_unit;
    last_at_ = now;
    if (status_.received == 1) window_start_ = now, window_count_ = 1;
    if (const double window = std::chrono::duration<double>(now - window_start_).count();
        window >= 1.0) {
      status_.per_second = (status_.received - window_count_) / window;
      window_start_ = now;
      window_count_ = status_.received;
    }
    const double unix_now =
        std::chrono::duration<double>(std::chrono::system_clock::now().time_since_epoch()).count();
    feed_.set(*command, {{"datagram", status_.received}, {"received_at", unix_now}});
  }
}

}  // namespace mimi
