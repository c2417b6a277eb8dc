// Copyright 2026 Mantis developers. Apache-2.0.
// `mantis interface list | show TYPE | package PKG`, after ros2 interface.
#include <CLI/CLI.hpp>

#include <iostream>
#include <set>
#include <sstream>
#include <string>

#include "mantis_interfaces/registry.hpp"
#include "mantis_interfaces/type_info.hpp"

namespace mi = mantis_interfaces;

namespace
{

bool is_comment_or_blank(const std::string & line)
{
  const auto p = line.find_first_not_of(" \t");
  return p == std::string::npos || line[p] == '#';
}

// Prints a definition; nested types are expanded below their field, one tab deeper,
// without their comments (as ros2 interface show does).
void show(const mi::TypeInfo & info, int depth)
{
  std::istringstream in{std::string(info.definition)};
  std::string line;
  const std::string indent(static_cast<std::size_t>(depth), '\t');
  while (std::getline(in, line)) {
    if (depth > 0 && is_comment_or_blank(line)) {continue;}
    std::cout << indent << line << "\n";
    if (is_comment_or_blank(line)) {continue;}
    std::istringstream words(line);
    std::string type, name;
    words >> type >> name;
    if (name.find('=') != std::string::npos || type.find('=') != std::string::npos) {continue;}
    for (const mi::FieldInfo & f : info.fields()) {
      if (f.name == name && f.type == mi::TypeId::kNested) {
        show(f.nested(), depth + 1);
      }
    }
  }
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{"Show information about ROS 2 message and service types known to Mantis."};
  app.require_subcommand(1);
  auto * list = app.add_subcommand("list", "List every message and service type");
  bool only_msgs = false, only_srvs = false;
  list->add_flag("-m,--only-msgs", only_msgs, "Only messages");
  list->add_flag("-s,--only-srvs", only_srvs, "Only services");
  auto * show_cmd = app.add_subcommand("show", "Print a type's definition (nested types expanded)");
  std::string type_name;
  show_cmd->add_option("type", type_name, "e.g. sensor_msgs/msg/Image or sensor_msgs/srv/SetCameraInfo")
    ->required();
  auto * pkg_cmd = app.add_subcommand("package", "List the types of one package");
  std::string pkg;
  pkg_cmd->add_option("package", pkg, "e.g. sensor_msgs")->required();
  auto * pkgs_cmd = app.add_subcommand("packages", "List the packages that define types");
  CLI11_PARSE(app, argc, argv);

  std::set<std::string> services;
  for (const mi::ServiceInfo * s : mi::all_services()) {services.insert(std::string(s->ros_name));}
  auto is_service_part = [](std::string_view name) {
      return name.find("/srv/") != std::string_view::npos;
    };

  if (*list) {
    if (!only_srvs) {
      std::cout << "Messages:\n";
      for (const mi::TypeInfo * t : mi::all_types()) {
        if (!is_service_part(t->ros_name)) {std::cout << "    " << t->ros_name << "\n";}
      }
    }
    if (!only_msgs) {
      std::cout << "Services:\n";
      for (const std::string & s : services) {std::cout << "    " << s << "\n";}
    }
    return 0;
  }
  if (*pkgs_cmd) {
    std::set<std::string> pkgs;
    for (const mi::TypeInfo * t : mi::all_types()) {
      pkgs.insert(std::string(t->ros_name.substr(0, t->ros_name.find('/'))));
    }
    for (const std::string & p : pkgs) {std::cout << p << "\n";}
    return 0;
  }
  if (*pkg_cmd) {
    bool any = false;
    for (const mi::TypeInfo * t : mi::all_types()) {
      if (t->ros_name.substr(0, t->ros_name.find('/')) == pkg && !is_service_part(t->ros_name)) {
        std::cout << t->ros_name << "\n";
        any = true;
      }
    }
    for (const std::string & s : services) {
      if (s.substr(0, s.find('/')) == pkg) {std::cout << s << "\n"; any = true;}
    }
    if (!any) {
      std::cerr << "Unknown package '" << pkg << "' (see 'mantis interface packages')\n";
      return 1;
    }
    return 0;
  }
  if (const mi::ServiceInfo * s = mi::find_service(type_name)) {
    show(*s->request, 0);
    std::cout << "---\n";
    show(*s->response, 0);
    return 0;
  }
  if (const mi::TypeInfo * t = mi::find_type(type_name)) {
    show(*t, 0);
    return 0;
  }
  std::cerr << "Unknown type '" << type_name
            << "' (expected e.g. sensor_msgs/msg/Image; see 'mantis interface list')\n";
  return 1;
}
