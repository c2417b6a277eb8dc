#include "config.hpp"

#include <cstdlib>

namespace mantis::rmw::cyclone {

std::string domain_config(bool localhost_only) {
  std::string xml = "<CycloneDDS><Domain Id=\"any\">";
  if (localhost_only) {
    xml +=
        "<General>"
        "<Interfaces><NetworkInterface address=\"127.0.0.1\" multicast=\"true\"/></Interfaces>"
        "<MaxMessageSize>65000B</MaxMessageSize>"
        "<FragmentSize>62000B</FragmentSize>"
        "</General>";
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

}  // namespace mantis::rmw::cyclone
