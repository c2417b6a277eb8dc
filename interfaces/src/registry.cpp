// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_interfaces/registry.hpp"

#include <algorithm>
#include <map>
#include <mutex>
#include <string>

namespace mantis_interfaces
{
namespace
{

struct Registry
{
  std::mutex mutex;
  std::map<std::string, const TypeInfo *, std::less<>> types;      // every accepted name
  std::map<std::string, const TypeInfo *, std::less<>> by_ros_name;
  std::map<std::string, const ServiceInfo *, std::less<>> services;
  std::map<std::string, const ServiceInfo *, std::less<>> by_service_name;
};

Registry & registry()
{
  static Registry r;
  return r;
}

}  // namespace

bool register_package(
  const char * /*package*/, const Registration * types, std::size_t type_count,
  const ServiceInfo & (* const * services)(), std::size_t service_count)
{
  Registry & r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  for (std::size_t i = 0; i < type_count; ++i) {
    const TypeInfo & info = types[i].info();
    r.by_ros_name[std::string(info.ros_name)] = &info;
    r.types[std::string(info.ros_name)] = &info;
    r.types[std::string(info.dds_name)] = &info;
    r.types.emplace(std::string(info.short_name), &info);
  }
  for (std::size_t i = 0; i < service_count; ++i) {
    const ServiceInfo & info = services[i]();
    r.by_service_name[std::string(info.ros_name)] = &info;
    r.services[std::string(info.ros_name)] = &info;
    std::string shortname(info.ros_name);
    auto pos = shortname.find("/srv/");
    if (pos != std::string::npos) {
      shortname.erase(pos, 4);
    }
    r.services.emplace(shortname, &info);
  }
  return true;
}

const TypeInfo * find_type(std::string_view name)
{
  Registry & r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.types.find(name);
  return it == r.types.end() ? nullptr : it->second;
}

const ServiceInfo * find_service(std::string_view name)
{
  Registry & r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  auto it = r.services.find(name);
  return it == r.services.end() ? nullptr : it->second;
}

std::vector<const TypeInfo *> all_types()
{
  Registry & r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<const TypeInfo *> out;
  for (const auto & [name, info] : r.by_ros_name) {
    out.push_back(info);
  }
  return out;
}

std::vector<const ServiceInfo *> all_services()
{
  Registry & r = registry();
  std::lock_guard<std::mutex> lock(r.mutex);
  std::vector<const ServiceInfo *> out;
  for (const auto & [name, info] : r.by_service_name) {
    out.push_back(info);
  }
  return out;
}

}  // namespace mantis_interfaces
