// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_CONTAINER__COMPONENT_HPP_
#define MANTIS_CONTAINER__COMPONENT_HPP_

/// @file
/// Composable components, as rclcpp_components: a class constructed from
/// `const mantis::NodeOptions &` (a mantis::Node itself, or a class with `get_node()`),
/// registered once in its shared library:
///
///   namespace mantis_scanner { class ScannerDriver : public mantis::Node { public:
///     explicit ScannerDriver(const mantis::NodeOptions & o) : Node("scanner_driver", o) {...} }; }
///   MANTIS_REGISTER_COMPONENT(mantis_scanner::ScannerDriver)
///
/// and listed in the install tree's component index by the CMake function
/// mantis_register_component(TARGET lib PLUGIN mantis_scanner::ScannerDriver EXECUTABLE name),
/// which also builds a standalone executable running the same class.

#include <functional>
#include <memory>
#include <string>
#include <type_traits>
#include <vector>

#include "mantis_runtime/node.hpp"
#include "mantis_runtime/node_options.hpp"

namespace mantis::components
{

/// A constructed component: the object (type-erased) and its node.
struct NodeInstance
{
  std::shared_ptr<void> instance;
  std::shared_ptr<Node> node;

  template<class C>
  static NodeInstance make(const NodeOptions & options)
  {
    auto object = std::make_shared<C>(options);
    NodeInstance out;
    if constexpr (std::is_base_of_v<Node, C>) {
      out.node = object;
    } else {
      out.node = object->get_node();
    }
    out.instance = std::move(object);
    return out;
  }
};

using Factory = std::function<NodeInstance(const NodeOptions &)>;

/// Called at library load time by MANTIS_REGISTER_COMPONENT.
bool register_factory(const std::string & class_name, Factory factory);
/// nullptr when no loaded library registered `class_name`.
const Factory * find_factory(const std::string & class_name);
std::vector<std::string> registered_classes();

}  // namespace mantis::components

#define MANTIS_COMPONENT_CAT_(a, b) a ## b
#define MANTIS_COMPONENT_CAT(a, b) MANTIS_COMPONENT_CAT_(a, b)
/// Registers a component class (fully qualified name) with the container's factory table.
#define MANTIS_REGISTER_COMPONENT(Class) \
  namespace { \
  const bool MANTIS_COMPONENT_CAT(mantis_component_registered_, __LINE__) = \
    ::mantis::components::register_factory(#Class, \
      [](const ::mantis::NodeOptions & options) { \
        return ::mantis::components::NodeInstance::make<Class>(options); \
      }); \
  }

#endif  // MANTIS_CONTAINER__COMPONENT_HPP_
