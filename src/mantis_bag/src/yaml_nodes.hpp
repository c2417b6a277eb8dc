#pragma once
// yaml-cpp conversions shared by qos_yaml.cpp and metadata.cpp (internal; keeps yaml-cpp out
// of the public headers).

#include <yaml-cpp/yaml.h>

#include <string>
#include <vector>

#include "mantis_bag/qos_yaml.hpp"

namespace mantis_bag::detail
{

void emit_qos_profiles(YAML::Emitter & out, const std::vector<QosProfile> & profiles);
/// `node` is a sequence of maps, or a string holding such YAML (rosbag2 <= 8).
std::vector<QosProfile> parse_qos_profiles(const YAML::Node & node, const std::string & source);

}  // namespace mantis_bag::detail
