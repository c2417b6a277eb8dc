// Copyright 2026 Mantis developers. Apache-2.0.
// `mantis param list|get|set|describe|dump|load`, after ros2 param, through the six
// rcl_interfaces parameter services every node serves.
#include <CLI/CLI.hpp>

#include <algorithm>
#include <iostream>
#include <map>
#include <memory>
#include <optional>
#include <string>

#include <yaml-cpp/yaml.h>

#include "cli_common.hpp"
#include "mantis_runtime/parameter_yaml.hpp"
#include "rcl_interfaces/srv/describe_parameters.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "rcl_interfaces/srv/list_parameters.hpp"
#include "rcl_interfaces/srv/set_parameters.hpp"

namespace rs = rcl_interfaces::srv;
using mantis::ParameterType;
using mantis::ParameterValue;

namespace
{

std::chrono::nanoseconds g_timeout{std::chrono::seconds(5)};

std::vector<std::string> list_names(const std::shared_ptr<mantis::Node> & node,
  const std::string & fqn)
{
  rs::ListParameters::Request req;
  auto res = mantis_cli::call_service<rs::ListParameters>(node, fqn + "/list_parameters", req,
      g_timeout);
  auto names = res.result.names;
  std::sort(names.begin(), names.end());
  return names;
}

std::vector<ParameterValue> get_values(const std::shared_ptr<mantis::Node> & node,
  const std::string & fqn, const std::vector<std::string> & names)
{
  rs::GetParameters::Request req;
  req.names = names;
  auto res = mantis_cli::call_service<rs::GetParameters>(node, fqn + "/get_parameters", req,
      g_timeout);
  std::vector<ParameterValue> out;
  for (const auto & v : res.values) {out.push_back(ParameterValue::from_msg(v));}
  return out;
}

std::string type_word(ParameterType t)
{
  switch (t) {
    case ParameterType::kBool: return "Boolean";
    case ParameterType::kInteger: return "Integer";
    case ParameterType::kDouble: return "Double";
    case ParameterType::kString: return "String";
    case ParameterType::kByteArray: return "Byte";
    case ParameterType::kBoolArray: return "Boolean";
    case ParameterType::kIntegerArray: return "Integer";
    case ParameterType::kDoubleArray: return "Double";
    case ParameterType::kStringArray: return "String";
    default: return "";
  }
}

// A scalar or sequence of a parameter value, typed so that reloading gives the same type:
// doubles keep their decimal point, strings are quoted.
void emit_value(YAML::Emitter & out, const ParameterValue & v)
{
  auto emit_double = [&](double d) {out << ParameterValue(d).to_string();};
  switch (v.type()) {
    case ParameterType::kBool: out << v.get<bool>(); break;
    case ParameterType::kInteger: out << v.get<int64_t>(); break;
    case ParameterType::kDouble: emit_double(v.get<double>()); break;
    case ParameterType::kString: out << YAML::SingleQuoted << v.get<std::string>(); break;
    case ParameterType::kByteArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (auto b : v.get<std::vector<uint8_t>>()) {out << static_cast<int>(b);}
      out << YAML::EndSeq; break;
    case ParameterType::kBoolArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (bool b : v.get<std::vector<bool>>()) {out << b;}
      out << YAML::EndSeq; break;
    case ParameterType::kIntegerArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (auto i : v.get<std::vector<int64_t>>()) {out << i;}
      out << YAML::EndSeq; break;
    case ParameterType::kDoubleArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (double d : v.get<std::vector<double>>()) {emit_double(d);}
      out << YAML::EndSeq; break;
    case ParameterType::kStringArray:
      out << YAML::Flow << YAML::BeginSeq;
      for (const auto & s : v.get<std::vector<std::string>>()) {out << YAML::SingleQuoted << s;}
      out << YAML::EndSeq; break;
    default: out << YAML::Null; break;
  }
}

// Dotted names nest ("stage.axis" -> stage: {axis: ...}), as ros2 param dump writes them.
struct Tree
{
  std::optional<ParameterValue> value;
  std::map<std::string, Tree> children;
};

void emit_tree(YAML::Emitter & out, const Tree & t)
{
  out << YAML::BeginMap;
  for (const auto & [k, child] : t.children) {
    out << YAML::Key << k << YAML::Value;
    if (child.value) {emit_value(out, *child.value);} else {emit_tree(out, child);}
  }
  out << YAML::EndMap;
}

int print_set_results(const std::vector<mantis::Parameter> & params,
  const rs::SetParameters::Response & res, bool name_each)
{
  int rc = 0;
  for (std::size_t i = 0; i < res.results.size() && i < params.size(); ++i) {
    const auto & r = res.results[i];
    const std::string what = name_each ? "Set parameter " + params[i].name : "Set parameter";
    if (r.successful) {
      std::cout << what << " successful\n";
    } else {
      std::cout << what << " failed" << (r.reason.empty() ? "" : ": " + r.reason) << "\n";
      rc = 1;
    }
  }
  return rc;
}

}  // namespace

int main(int argc, char ** argv)
{
  CLI::App app{
    "Inspect and change parameters of running nodes (ros2 param style), through their "
    "parameter services (~/list_parameters, ~/get_parameters, ~/set_parameters, "
    "~/describe_parameters)."};
  app.require_subcommand(1);
  double spin_time = 2.0;
  app.add_option("--spin-time", spin_time, "Seconds to wait for discovery and for each service")
  ->capture_default_str();
  std::string node_name, name, value, file;
  auto * list = app.add_subcommand("list", "List parameter names of one node (all nodes when omitted)");
  list->add_option("node", node_name, "Node name, e.g. /camera/driver");
  auto * get = app.add_subcommand("get", "Print a parameter's type and value");
  get->add_option("node", node_name, "Node name")->required();
  get->add_option("name", name, "Parameter name")->required();
  auto * set = app.add_subcommand("set", "Set a parameter; VALUE is read as YAML (2.5, true, [1, 2], 'text')");
  set->add_option("node", node_name, "Node name")->required();
  set->add_option("name", name, "Parameter name")->required();
  set->add_option("value", value, "New value")->required();
  auto * describe = app.add_subcommand("describe", "Print a parameter's descriptor");
  describe->add_option("node", node_name, "Node name")->required();
  describe->add_option("name", name, "Parameter name")->required();
  auto * dump = app.add_subcommand("dump", "Print all parameters of a node as a ROS 2 parameter file");
  dump->add_option("node", node_name, "Node name")->required();
  auto * load = app.add_subcommand("load", "Set parameters from a ROS 2 parameter file");
  load->add_option("node", node_name, "Node name")->required();
  load->add_option("file", file, "Parameter file (YAML)")->required()->check(CLI::ExistingFile);
  CLI11_PARSE(app, argc, argv);

  try {
    g_timeout = std::chrono::duration_cast<std::chrono::nanoseconds>(
      std::chrono::duration<double>(std::max(spin_time, 0.1) + 3.0));
    auto cli = mantis_cli::make_cli_node(argv[0], "param");
    const auto & node = cli.node;
    const std::string fqn = mantis_cli::node_fqn(node_name);
    auto has_service = [&](const std::string & n) {
        auto s = node->get_service_names_and_types();
        return s.count(n) > 0;
      };

    if (*list) {
      std::vector<std::string> nodes;
      if (node_name.empty()) {
        mantis_cli::settle_graph(*node, spin_time);
        for (const auto & n : node->get_node_names()) {
          if (has_service(n + "/list_parameters")) {nodes.push_back(n);}
        }
        std::sort(nodes.begin(), nodes.end());
      } else {
        nodes.push_back(fqn);
      }
      for (const auto & n : nodes) {
        if (node_name.empty()) {std::cout << n << ":\n";}
        for (const auto & p : list_names(node, n)) {std::cout << "  " << p << "\n";}
      }
      return 0;
    }
    if (*get) {
      const auto values = get_values(node, fqn, {name});
      if (values.empty() || values[0].type() == ParameterType::kNotSet) {
        std::cout << "Parameter not set.\n";
        return 1;
      }
      const auto & v = values[0];
      const bool array = v.type() >= ParameterType::kByteArray;
      std::cout << type_word(v.type()) << (array ? " values are: " : " value is: ")
                << (v.type() == ParameterType::kString ? v.get<std::string>() : v.to_string())
                << "\n";
      return 0;
    }
    if (*set) {
      mantis::Parameter p{name, mantis::parse_parameter_value(value)};
      rs::SetParameters::Request req;
      req.parameters.push_back(p.to_msg());
      auto res = mantis_cli::call_service<rs::SetParameters>(node, fqn + "/set_parameters", req,
          g_timeout);
      return print_set_results({p}, res, false);
    }
    if (*describe) {
      rs::DescribeParameters::Request req;
      req.names = {name};
      auto res = mantis_cli::call_service<rs::DescribeParameters>(
        node, fqn + "/describe_parameters", req, g_timeout);
      if (res.descriptors.empty()) {
        std::cerr << "Parameter '" << name << "' is not declared on " << fqn << "\n";
        return 1;
      }
      const auto & d = res.descriptors[0];
      std::cout << "Parameter name: " << d.name << "\n"
                << "  Type: " << mantis::to_string(static_cast<ParameterType>(d.type)) << "\n";
      if (!d.description.empty()) {std::cout << "  Description: " << d.description << "\n";}
      std::cout << "  Constraints:\n";
      if (d.read_only) {std::cout << "    Read only: true\n";}
      if (d.dynamic_typing) {std::cout << "    Dynamic typing: true\n";}
      for (const auto & r : d.integer_range) {
        std::cout << "    Min value: " << r.from_value << "\n    Max value: " << r.to_value << "\n";
        if (r.step != 0) {std::cout << "    Step: " << r.step << "\n";}
      }
      for (const auto & r : d.floating_point_range) {
        std::cout << "    Min value: " << r.from_value << "\n    Max value: " << r.to_value << "\n";
        if (r.step != 0) {std::cout << "    Step: " << r.step << "\n";}
      }
      if (!d.additional_constraints.empty()) {std::cout << "    " << d.additional_constraints << "\n";}
      return 0;
    }
    if (*dump) {
      const auto names = list_names(node, fqn);
      const auto values = get_values(node, fqn, names);
      Tree root;
      for (std::size_t i = 0; i < names.size() && i < values.size(); ++i) {
        Tree * t = &root;
        std::size_t start = 0;
        while (true) {
          const auto dot = names[i].find('.', start);
          t = &t->children[names[i].substr(start, dot - start)];
          if (dot == std::string::npos) {break;}
          start = dot + 1;
        }
        t->value = values[i];
      }
      YAML::Emitter out;
      out << YAML::BeginMap << YAML::Key << fqn << YAML::Value << YAML::BeginMap
          << YAML::Key << "ros__parameters" << YAML::Value;
      emit_tree(out, root);
      out << YAML::EndMap << YAML::EndMap;
      std::cout << out.c_str() << "\n";
      return 0;
    }
    // load
    const auto params = mantis::load_parameter_file(file, fqn);
    if (params.empty()) {
      std::cerr << file << ": no parameters for " << fqn << "\n";
      return 1;
    }
    rs::SetParameters::Request req;
    for (const auto & p : params) {req.parameters.push_back(p.to_msg());}
    auto res = mantis_cli::call_service<rs::SetParameters>(node, fqn + "/set_parameters", req,
        g_timeout);
    return print_set_results(params, res, true);
  } catch (const std::exception & e) {
    std::cerr << "mantis param: " << e.what() << "\n";
    return 1;
  }
}
