// Options of a node (rclcpp::NodeOptions): context, arguments (--ros-args
// remaps and parameters for this node only), parameter overrides,
// intra-process, parameter services, /rosout.
//
//   mantis::NodeOptions opts;
//   opts.arguments({"--ros-args", "-r", "image:=/camera/image", "-r", "__ns:=/robot"})
//       .parameter_overrides({{"rate", 10.0}})
//       .use_intra_process_comms(true);
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "mantis_runtime/context.hpp"
#include "mantis_runtime/parameter_value.hpp"

namespace mantis {

class NodeOptions {
 public:
  NodeOptions() = default;

  /// Null: the default context.
  const std::shared_ptr<Context>& context() const { return context_; }
  NodeOptions& context(std::shared_ptr<Context> c) { context_ = std::move(c); return *this; }

  /// Node-local argument vector; only its --ros-args part is read (a leading
  /// "--ros-args" is optional). Its rules win over the context's.
  const std::vector<std::string>& arguments() const { return arguments_; }
  NodeOptions& arguments(std::vector<std::string> a) { arguments_ = std::move(a); return *this; }

  /// Highest-priority parameter values (after files and -p arguments).
  const std::vector<Parameter>& parameter_overrides() const { return overrides_; }
  NodeOptions& parameter_overrides(std::vector<Parameter> p) { overrides_ = std::move(p); return *this; }
  NodeOptions& append_parameter_override(const std::string& name, ParameterValue v) {
    overrides_.push_back({name, std::move(v)});
    return *this;
  }

  /// Use the context's global --ros-args (default true).
  bool use_global_arguments() const { return use_global_arguments_; }
  NodeOptions& use_global_arguments(bool v) { use_global_arguments_ = v; return *this; }

  /// Zero-copy delivery between publishers and subscriptions of the context (default true).
  bool use_intra_process_comms() const { return use_intra_process_; }
  NodeOptions& use_intra_process_comms(bool v) { use_intra_process_ = v; return *this; }

  /// Serve the six ROS 2 parameter services under ~/ (default true).
  bool start_parameter_services() const { return start_parameter_services_; }
  NodeOptions& start_parameter_services(bool v) { start_parameter_services_ = v; return *this; }

  /// Publish ParameterEvent messages on /parameter_events (default true).
  bool start_parameter_event_publisher() const { return parameter_events_; }
  NodeOptions& start_parameter_event_publisher(bool v) { parameter_events_ = v; return *this; }

  /// Publish log records on /rosout (default true).
  bool enable_rosout() const { return enable_rosout_; }
  NodeOptions& enable_rosout(bool v) { enable_rosout_ = v; return *this; }

  /// Declaring a parameter that has an override is not required: every
  /// override becomes a parameter (default false, as in ROS).
  bool automatically_declare_parameters_from_overrides() const { return auto_declare_; }
  NodeOptions& automatically_declare_parameters_from_overrides(bool v) { auto_declare_ = v; return *this; }

  /// set_parameter on an undeclared name declares it (default false).
  bool allow_undeclared_parameters() const { return allow_undeclared_; }
  NodeOptions& allow_undeclared_parameters(bool v) { allow_undeclared_ = v; return *this; }

 private:
  std::shared_ptr<Context> context_;
  std::vector<std::string> arguments_;
  std::vector<Parameter> overrides_;
  bool use_global_arguments_ = true;
  bool use_intra_process_ = true;
  bool start_parameter_services_ = true;
  bool parameter_events_ = true;
  bool enable_rosout_ = true;
  bool auto_declare_ = false;
  bool allow_undeclared_ = false;
};

}  // namespace mantis
