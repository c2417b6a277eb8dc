#include <cstdlib>
#include <stdexcept>
#include <string>

#include "mantis_rmw/middleware.hpp"

namespace mantis::rmw {

namespace {

std::string getenv_string(const char* name) {
  const char* v = std::getenv(name);
  return v != nullptr ? std::string(v) : std::string();
}

}  // namespace

std::uint32_t domain_id_from_environment() {
  const std::string value = getenv_string("ROS_DOMAIN_ID");
  if (value.empty()) {
    return 0;
  }
  std::size_t consumed = 0;
  unsigned long id = 0;
  bool ok = value.find_first_not_of("0123456789") == std::string::npos;
  if (ok) {
    try {
      id = std::stoul(value, &consumed);
    } catch (const std::out_of_range&) {
      ok = false;
    }
  }
  if (!ok || consumed != value.size() || id > kMaxDomainId) {
    throw std::invalid_argument("ROS_DOMAIN_ID='" + value + "': expected an integer in 0.." +
                                std::to_string(kMaxDomainId));
  }
  return static_cast<std::uint32_t>(id);
}

bool localhost_only_from_environment() {
  return getenv_string("ROS_LOCALHOST_ONLY") == "1" ||
         getenv_string("ROS_AUTOMATIC_DISCOVERY_RANGE") == "LOCALHOST";
}

ParticipantOptions ParticipantOptions::from_environment() {
  ParticipantOptions options;
  options.localhost_only = localhost_only_from_environment();
  return options;
}

const char* to_string(EntityKind kind) {
  switch (kind) {
    case EntityKind::participant: return "participant";
    case EntityKind::writer: return "writer";
    case EntityKind::reader: return "reader";
  }
  return "unknown";
}

const char* to_string(QosEventKind kind) {
  switch (kind) {
    case QosEventKind::offered_incompatible_qos: return "offered_incompatible_qos";
    case QosEventKind::requested_incompatible_qos: return "requested_incompatible_qos";
    case QosEventKind::sample_lost: return "sample_lost";
    case QosEventKind::offered_deadline_missed: return "offered_deadline_missed";
    case QosEventKind::requested_deadline_missed: return "requested_deadline_missed";
  }
  return "unknown";
}

}  // namespace mantis::rmw

#include "mantis_rmw/discovery.hpp"

namespace mantis::rmw {

std::vector<std::string> static_peers_from_environment() {
  std::string var = "MANTIS_DDS_PEERS";
  std::string value = getenv_string(var.c_str());
  if (value.empty()) {
    var = "ROS_STATIC_PEERS";
    value = getenv_string(var.c_str());
  }
  std::vector<std::string> peers;
  std::string current;
  auto flush = [&] {
    if (!current.empty()) {
      peers.push_back(current);
      current.clear();
    }
  };
  for (char c : value) {
    if (c == ';' || c == ',') {
      flush();
    } else if (c == ' ' || c == '\t') {
      continue;
    } else if ((c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '.' ||
               c == ':' || c == '_' || c == '-') {
      current += c;
    } else {
      throw std::invalid_argument(var + "='" + value + "': unexpected character '" + std::string(1, c) +
                                  "'; expected addresses or host names separated by ';'");
    }
  }
  flush();
  return peers;
}

bool multicast_discovery_off_from_environment() { return getenv_string("ROS_AUTOMATIC_DISCOVERY_RANGE") == "OFF"; }

}  // namespace mantis::rmw
