#include "mantis_rmw/cyclonedds_config.hpp"

#include <cstdlib>
#include <vector>

#include "mantis_rmw/discovery.hpp"

namespace mantis::rmw {

std::string cyclonedds_domain_config(bool localhost_only) {
  std::string xml = "<CycloneDDS><Domain Id=\"any\">";
  if (localhost_only) {
    xml +=
        "<General>"
        "<Interfaces><NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/></Interfaces>"
        "<MaxMessageSize>65000B</MaxMessageSize>"
        "<FragmentSize>62000B</FragmentSize>"
        "</General>";
  }
  if (!localhost_only) {
    const std::vector<std::string> peers = static_peers_from_environment();
    const bool multicast_off = multicast_discovery_off_from_environment();
    if (multicast_off) {
      xml += "<General><AllowMulticast>false</AllowMulticast></General>";
    }
    if (!peers.empty() || multicast_off) {
      // Fixed participant indices give fixed unicast ports, which is what a
      // peer without a port is probed on (indices 0..MaxAutoParticipantIndex).
      xml += "<Discovery><ParticipantIndex>auto</ParticipantIndex><MaxAutoParticipantIndex>32</MaxAutoParticipantIndex>";
      if (!peers.empty()) {
        xml += "<Peers>";
        for (const auto& p : peers) {
          xml += "<Peer address=\"" + p + "\"/>";
        }
        xml += "</Peers>";
      }
      xml += "</Discovery>";
    }
  }
  xml += "<Internal><SocketReceiveBufferSize min=\"default\" max=\"16MiB\"/></Internal>";
  xml += "</Domain></CycloneDDS>";
  const char* user = std::getenv("CYCLONEDDS_URI");
  if (user != nullptr && *user != '\0') {
    xml += ",";
    xml += user;
  }
  return xml;
}

}  // namespace mantis::rmw
