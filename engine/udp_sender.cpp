#include "engine/udp_sender.h"

#include <sys/socket.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include "engine/udp_address.h"

namespace mimi {

UdpSender::UdpSender(const sockaddr_in& to)
    : to_(to),
      address_(address_text(to)),
      socket_(::socket(AF_INET, SOCK_DGRAM | SOCK_CLOEXEC, 0)) {
  if (socket_ < 0)
    throw std::runtime_error("cannot open a UDP socket to send to " + address_ + ": " +
                             std::strerror(errno));
}

UdpSender::~UdpSender() {
  ::close(socket_);
}

int UdpSender::send(std::string_view datagram, bool wait) const {
  const ssize_t n = ::sendto(socket_, datagram.data(), datagram.size(), wait ? 0 : MSG_DONTWAIT,
                             reinterpret_cast<const sockaddr*>(&to_), sizeof to_);
  return n < 0 ? errno : 0;
}

}  // namespace mimi
