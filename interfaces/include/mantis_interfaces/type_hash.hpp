// RIHS01 type hashes (REP-2011) of the generated interface types, computed by
// the generator exactly as ROS 2 Jazzy's rosidl does: "RIHS01_" + the SHA-256
// (hex) of the type description's canonical JSON. ROS 2 endpoints announce it
// in their USER_DATA as "typehash=<hash>;".
#ifndef MANTIS_INTERFACES__TYPE_HASH_HPP_
#define MANTIS_INTERFACES__TYPE_HASH_HPP_

#include <string_view>

namespace mantis_interfaces
{

/// "RIHS01_<64 hex>" for a message ("std_msgs/msg/String"), a service
/// ("std_srvs/srv/SetBool"), or a service's implicit Request, Response and
/// Event types ("std_srvs/srv/SetBool_Request"); empty for a name that is
/// not a generated type.
std::string_view type_hash(std::string_view ros_type_name);

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__TYPE_HASH_HPP_
