// Endpoint USER_DATA as ROS 2 Jazzy writes it (private to the library).
#pragma once

#include <string>
#include <string_view>

namespace mantis::detail {

/// "typehash=RIHS01_<hex>;" for the ROS type (message or service, see
/// mantis_interfaces/type_hash.hpp) followed by `user_data`; `user_data`
/// alone when it already has a typehash entry or the type has no hash.
std::string endpoint_user_data(std::string_view ros_type, const std::string& user_data);

}  // namespace mantis::detail
