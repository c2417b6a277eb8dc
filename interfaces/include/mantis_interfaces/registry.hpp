// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INTERFACES__REGISTRY_HPP_
#define MANTIS_INTERFACES__REGISTRY_HPP_

/// @file
/// Every generated type registers itself when libmantis_interfaces loads, so tools can find
/// a type's metadata (and with dynamic.hpp decode and encode it) from its name alone.

#include <cstddef>
#include <string_view>
#include <vector>

#include "mantis_interfaces/type_info.hpp"
#include "mantis_interfaces/type_support.hpp"

namespace mantis_interfaces
{

struct Registration
{
  const TypeInfo & (*info)();
};

template<class T>
constexpr Registration make_registration()
{
  return Registration{&TypeSupport<T>::info};
}

/// Called by generated code at load time.
bool register_package(
  const char * package, const Registration * types, std::size_t type_count,
  const ServiceInfo & (* const * services)(), std::size_t service_count);

/// Looks up a message type by ROS name (sensor_msgs/msg/Image), short name
/// (sensor_msgs/Image) or DDS name (sensor_msgs::msg::dds_::Image_). nullptr if unknown.
const TypeInfo * find_type(std::string_view name);
/// Looks up a service by ROS name (pkg/srv/Name) or short name (pkg/Name).
const ServiceInfo * find_service(std::string_view name);

/// All registered types and services, sorted by ROS name.
std::vector<const TypeInfo *> all_types();
std::vector<const ServiceInfo *> all_services();

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__REGISTRY_HPP_
