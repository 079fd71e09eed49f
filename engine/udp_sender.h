// A UDP socket that sends datagrams to one address: the session stream's and mimi send's.
#pragma once

#include <netinet/in.h>

#include <string>
#include <string_view>

namespace mimi {

class UdpSender {
 public:
  // Throws std::runtime_error when no socket can be opened.
  explicit UdpSender(const sockaddr_in& to);
  ~UdpSender();
  UdpSender(const UdpSender&) = delete;
  UdpSender& operator=(const UdpSender&) = delete;

  // 0 once sent, else the errno. Without wait, a full send buffer loses the datagram (EAGAIN)
  // instead of holding the caller.
  int send(std::string_view datagram, bool wait) const;

  const std::string& address() const { return address_; }  // "10.0.0.5:5005"

 private:
  sockaddr_in to_;
  std::string address_;
  int socket_ = -1;
};

}  // namespace mimi
