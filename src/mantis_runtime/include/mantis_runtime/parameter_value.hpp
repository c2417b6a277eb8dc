// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_RUNTIME__PARAMETER_VALUE_HPP_
#define MANTIS_RUNTIME__PARAMETER_VALUE_HPP_

/// @file
/// Parameter values, types and descriptors with ROS 2 semantics (rcl_interfaces), independent
/// of nodes: the Node stores them, the YAML loader produces them, the parameter services
/// convert them to and from rcl_interfaces messages.

#include <cstdint>
#include <optional>
#include <string>
#include <string_view>
#include <variant>
#include <vector>

#include "rcl_interfaces/msg/parameter.hpp"
#include "rcl_interfaces/msg/parameter_descriptor.hpp"
#include "rcl_interfaces/msg/parameter_value.hpp"

namespace mantis
{

/// Values of rcl_interfaces/msg/ParameterType.
enum class ParameterType : uint8_t
{
  kNotSet = 0, kBool = 1, kInteger = 2, kDouble = 3, kString = 4, kByteArray = 5,
  kBoolArray = 6, kIntegerArray = 7, kDoubleArray = 8, kStringArray = 9
};

/// "bool", "integer", "double", "string", "byte_array", ..., "not set" (ros2 param wording).
std::string_view to_string(ParameterType type);

class ParameterValue
{
public:
  ParameterValue() = default;
  ParameterValue(bool v) : value_(v) {}                                   // NOLINT
  ParameterValue(int v) : value_(static_cast<int64_t>(v)) {}              // NOLINT
  ParameterValue(int64_t v) : value_(v) {}                                // NOLINT
  ParameterValue(double v) : value_(v) {}                                 // NOLINT
  ParameterValue(std::string v) : value_(std::move(v)) {}                 // NOLINT
  ParameterValue(const char * v) : value_(std::string(v)) {}              // NOLINT
  ParameterValue(std::vector<uint8_t> v) : value_(std::move(v)) {}        // NOLINT
  ParameterValue(std::vector<bool> v) : value_(std::move(v)) {}           // NOLINT
  ParameterValue(std::vector<int64_t> v) : value_(std::move(v)) {}        // NOLINT
  ParameterValue(std::vector<double> v) : value_(std::move(v)) {}         // NOLINT
  ParameterValue(std::vector<std::string> v) : value_(std::move(v)) {}    // NOLINT

  ParameterType type() const { return static_cast<ParameterType>(value_.index()); }

  /// The value as T; throws std::invalid_argument naming both types when it holds another.
  /// get<double>() also accepts an integer value (as rclcpp does for YAML "1").
  template<class T>
  T get() const;

  /// YAML-like text: true, 42, 1.5, 'text', [1, 2].
  std::string to_string() const;

  rcl_interfaces::msg::ParameterValue to_msg() const;
  static ParameterValue from_msg(const rcl_interfaces::msg::ParameterValue & msg);

  bool operator==(const ParameterValue &) const = default;

private:
  std::variant<std::monostate, bool, int64_t, double, std::string, std::vector<uint8_t>,
    std::vector<bool>, std::vector<int64_t>, std::vector<double>, std::vector<std::string>> value_;
};

struct IntegerRange
{
  int64_t from_value = 0;
  int64_t to_value = 0;
  uint64_t step = 0;     ///< 0 = any value in the range
};

struct FloatingPointRange
{
  double from_value = 0;
  double to_value = 0;
  double step = 0;       ///< 0 = any value in the range
};

struct ParameterDescriptor
{
  std::string name;
  ParameterType type = ParameterType::kNotSet;
  std::string description;
  std::string additional_constraints;
  bool read_only = false;
  bool dynamic_typing = false;
  std::optional<IntegerRange> integer_range;
  std::optional<FloatingPointRange> floating_point_range;

  rcl_interfaces::msg::ParameterDescriptor to_msg() const;
};

struct Parameter
{
  std::string name;
  ParameterValue value;

  rcl_interfaces::msg::Parameter to_msg() const;
  static Parameter from_msg(const rcl_interfaces::msg::Parameter & msg);
  bool operator==(const Parameter &) const = default;
};

/// Checks a value against a declared parameter: type (unless dynamic_typing), ranges and
/// step. Returns an empty string when acceptable, otherwise the reason, e.g.
/// "parameter 'rate' expects type double, got string" or
/// "parameter 'rate' = 250.0 is outside [1.0, 100.0]".
std::string check_parameter_value(const ParameterDescriptor & descriptor, const ParameterValue & value);

}  // namespace mantis

#endif  // MANTIS_RUNTIME__PARAMETER_VALUE_HPP_
