#include <mantis_scanner/device.hpp>

#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <poll.h>
#include <stdexcept>
#include <string>
#include <termios.h>
#include <unistd.h>

namespace mantis_scanner
{

namespace
{
speed_t baud_constant(int baud)
{
  switch (baud) {
    case 9600: return B9600;
    case 19200: return B19200;
    case 38400: return B38400;
    case 57600: return B57600;
    case 115200: return B115200;
    case 230400: return B230400;
    default:
      throw std::invalid_argument("SerialStage: unsupported baud rate " + std::to_string(baud));
  }
}

std::int64_t parse_ticks(const std::string & reply, const std::string & prefix)
{
  if (reply.rfind(prefix + " ", 0) != 0) {
    throw std::runtime_error("SerialStage: expected '" + prefix + " <ticks>', got '" + reply + "'");
  }
  const std::string num = reply.substr(prefix.size() + 1);
  try {
    size_t used = 0;
    const long long v = std::stoll(num, &used);
    if (used != num.size()) {
      throw std::invalid_argument("trailing");
    }
    return v;
  } catch (const std::logic_error &) {
    throw std::runtime_error("SerialStage: bad tick count in reply '" + reply + "'");
  }
}
}  // namespace

SerialStage::SerialStage(const Options & options)
: options_(options)
{
  const speed_t speed = baud_constant(options_.baud);
  fd_ = ::open(options_.port.c_str(), O_RDWR | O_NOCTTY | O_CLOEXEC);
  if (fd_ < 0) {
    throw std::runtime_error("SerialStage: cannot open '" + options_.port + "': " + std::strerror(errno));
  }
  termios tio{};
  if (::tcgetattr(fd_, &tio) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("SerialStage: '" + options_.port + "' is not a terminal: " + err);
  }
  ::cfmakeraw(&tio);
  tio.c_cflag |= CLOCAL | CREAD;
  tio.c_cflag &= ~static_cast<tcflag_t>(CSTOPB | PARENB | CSIZE);
  tio.c_cflag |= CS8;
  tio.c_cc[VMIN] = 0;
  tio.c_cc[VTIME] = 0;
  ::cfsetispeed(&tio, speed);
  ::cfsetospeed(&tio, speed);
  if (::tcsetattr(fd_, TCSANOW, &tio) != 0) {
    const std::string err = std::strerror(errno);
    ::close(fd_);
    throw std::runtime_error("SerialStage: cannot configure '" + options_.port + "': " + err);
  }
  ::tcflush(fd_, TCIOFLUSH);
}

SerialStage::~SerialStage()
{
  if (fd_ >= 0) {
    ::close(fd_);
  }
}

std::string SerialStage::transact(const std::string & line)
{
  const std::string out = line + "\n";
  size_t sent = 0;
  while (sent < out.size()) {
    const ssize_t n = ::write(fd_, out.data() + sent, out.size() - sent);
    if (n < 0) {
      if (errno == EINTR) {continue;}
      throw std::runtime_error("SerialStage: write to '" + options_.port + "' failed: " + std::strerror(errno));
    }
    sent += static_cast<size_t>(n);
  }
  const auto deadline = std::chrono::steady_clock::now() + options_.timeout;
  for (;;) {
    const auto nl = pending_.find('\n');
    if (nl != std::string::npos) {
      std::string reply = pending_.substr(0, nl);
      pending_.erase(0, nl + 1);
      if (!reply.empty() && reply.back() == '\r') {
        reply.pop_back();
      }
      if (reply.rfind("ERR", 0) == 0) {
        throw std::runtime_error("SerialStage: stage rejected '" + line + "': " + reply);
      }
      return reply;
    }
    const auto left = std::chrono::duration_cast<std::chrono::milliseconds>(
      deadline - std::chrono::steady_clock::now()).count();
    if (left <= 0) {
      throw std::runtime_error("SerialStage: no reply to '" + line + "' from '" + options_.port + "' within " +
              std::to_string(options_.timeout.count()) + " ms");
    }
    pollfd p{fd_, POLLIN, 0};
    const int r = ::poll(&p, 1, static_cast<int>(left));
    if (r < 0) {
      if (errno == EINTR) {continue;}
      throw std::runtime_error("SerialStage: poll on '" + options_.port + "' failed: " + std::strerror(errno));
    }
    if (r == 0) {
      continue;
    }
    char buf[256];
    const ssize_t n = ::read(fd_, buf, sizeof(buf));
    if (n < 0) {
      if (errno == EINTR || errno == EAGAIN) {continue;}
      throw std::runtime_error("SerialStage: read from '" + options_.port + "' failed: " + std::strerror(errno));
    }
    if (n == 0) {
      // Hang-up (the other end closed); poll would spin.
      if (p.revents & POLLHUP) {
        throw std::runtime_error("SerialStage: '" + options_.port + "' hung up");
      }
      continue;
    }
    pending_.append(buf, static_cast<size_t>(n));
  }
}

std::int64_t SerialStage::move_to(double degrees)
{
  if (!std::isfinite(degrees)) {
    throw std::invalid_argument("SerialStage::move_to: angle must be finite");
  }
  char cmd[64];
  std::snprintf(cmd, sizeof(cmd), "MOVE %.4f", degrees);
  return parse_ticks(transact(cmd), "OK");
}

std::int64_t SerialStage::position()
{
  return parse_ticks(transact("POS?"), "POS");
}

void SerialStage::set_laser(bool on)
{
  const std::string reply = transact(on ? "LASER ON" : "LASER OFF");
  if (reply != "OK") {
    throw std::runtime_error("SerialStage: expected 'OK' to LASER, got '" + reply + "'");
  }
}

}  // namespace mantis_scanner
