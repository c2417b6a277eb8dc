// Discovery settings from the environment, applied by both plugins.
#pragma once

#include <string>
#include <vector>

namespace mantis::rmw {

/// Unicast discovery peers: MANTIS_DDS_PEERS, else ROS_STATIC_PEERS (ROS 2
/// Jazzy's name); addresses or host names separated by ';' or ','
/// (whitespace ignored). Participants also send discovery to these, so hosts
/// find each other where multicast does not pass. Ignored with
/// localhost_only. Throws std::invalid_argument naming the variable for an
/// entry with characters outside [A-Za-z0-9.:_-].
std::vector<std::string> static_peers_from_environment();

/// True for ROS_AUTOMATIC_DISCOVERY_RANGE=OFF: no multicast discovery; only
/// the static peers are contacted.
bool multicast_discovery_off_from_environment();

}  // namespace mantis::rmw
