// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_runtime/parameter_value.hpp"

#include <charconv>
#include <cmath>
#include <sstream>
#include <stdexcept>

namespace mantis
{

std::string_view to_string(ParameterType type)
{
  switch (type) {
    case ParameterType::kNotSet: return "not set";
    case ParameterType::kBool: return "bool";
    case ParameterType::kInteger: return "integer";
    case ParameterType::kDouble: return "double";
    case ParameterType::kString: return "string";
    case ParameterType::kByteArray: return "byte_array";
    case ParameterType::kBoolArray: return "bool_array";
    case ParameterType::kIntegerArray: return "integer_array";
    case ParameterType::kDoubleArray: return "double_array";
    case ParameterType::kStringArray: return "string_array";
  }
  return "unknown";
}

namespace
{

template<class T>
constexpr ParameterType type_of()
{
  if constexpr (std::is_same_v<T, bool>) {return ParameterType::kBool;}
  if constexpr (std::is_same_v<T, int64_t>) {return ParameterType::kInteger;}
  if constexpr (std::is_same_v<T, double>) {return ParameterType::kDouble;}
  if constexpr (std::is_same_v<T, std::string>) {return ParameterType::kString;}
  if constexpr (std::is_same_v<T, std::vector<uint8_t>>) {return ParameterType::kByteArray;}
  if constexpr (std::is_same_v<T, std::vector<bool>>) {return ParameterType::kBoolArray;}
  if constexpr (std::is_same_v<T, std::vector<int64_t>>) {return ParameterType::kIntegerArray;}
  if constexpr (std::is_same_v<T, std::vector<double>>) {return ParameterType::kDoubleArray;}
  if constexpr (std::is_same_v<T, std::vector<std::string>>) {return ParameterType::kStringArray;}
  return ParameterType::kNotSet;
}

std::string format_double(double d)
{
  if (std::isnan(d)) {return ".nan";}
  if (std::isinf(d)) {return d > 0 ? ".inf" : "-.inf";}
  char buf[64];
  auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), d);
  (void)ec;
  std::string s(buf, p);
  if (s.find_first_of(".e") == std::string::npos) {s += ".0";}
  return s;
}

template<class V, class F>
std::string join(const V & values, F && fmt)
{
  std::string out = "[";
  for (std::size_t i = 0; i < values.size(); ++i) {
    if (i) {out += ", ";}
    out += fmt(values[i]);
  }
  return out + "]";
}

}  // namespace

template<class T>
T ParameterValue::get() const
{
  if constexpr (std::is_same_v<T, double>) {
    if (type() == ParameterType::kInteger) {
      return static_cast<double>(std::get<int64_t>(value_));
    }
  }
  if constexpr (std::is_same_v<T, int>) {
    return static_cast<int>(get<int64_t>());
  } else {
    if (type() != type_of<T>()) {
      throw std::invalid_argument("parameter value has type " + std::string(mantis::to_string(type())) +
              ", requested as " + std::string(mantis::to_string(type_of<T>())));
    }
    return std::get<T>(value_);
  }
}

template bool ParameterValue::get<bool>() const;
template int ParameterValue::get<int>() const;
template int64_t ParameterValue::get<int64_t>() const;
template double ParameterValue::get<double>() const;
template std::string ParameterValue::get<std::string>() const;
template std::vector<uint8_t> ParameterValue::get<std::vector<uint8_t>>() const;
template std::vector<bool> ParameterValue::get<std::vector<bool>>() const;
template std::vector<int64_t> ParameterValue::get<std::vector<int64_t>>() const;
template std::vector<double> ParameterValue::get<std::vector<double>>() const;
template std::vector<std::string> ParameterValue::get<std::vector<std::string>>() const;

std::string ParameterValue::to_string() const
{
  auto quote = [](const std::string & s) {return "'" + s + "'";};
  switch (type()) {
    case ParameterType::kNotSet: return "not set";
    case ParameterType::kBool: return std::get<bool>(value_) ? "true" : "false";
    case ParameterType::kInteger: return std::to_string(std::get<int64_t>(value_));
    case ParameterType::kDouble: return format_double(std::get<double>(value_));
    case ParameterType::kString: return quote(std::get<std::string>(value_));
    case ParameterType::kByteArray:
      return join(std::get<std::vector<uint8_t>>(value_), [](uint8_t b) {return std::to_string(b);});
    case ParameterType::kBoolArray: {
        const auto & v = std::get<std::vector<bool>>(value_);
        std::vector<std::string> s;
        for (bool b : v) {s.push_back(b ? "true" : "false");}
        return join(s, [](const std::string & x) {return x;});
      }
    case ParameterType::kIntegerArray:
      return join(std::get<std::vector<int64_t>>(value_), [](int64_t x) {return std::to_string(x);});
    case ParameterType::kDoubleArray:
      return join(std::get<std::vector<double>>(value_), format_double);
    case ParameterType::kStringArray:
      return join(std::get<std::vector<std::string>>(value_), quote);
  }
  return {};
}

rcl_interfaces::msg::ParameterValue ParameterValue::to_msg() const
{
  rcl_interfaces::msg::ParameterValue m;
  m.type = static_cast<uint8_t>(type());
  switch (type()) {
    case ParameterType::kNotSet: break;
    case ParameterType::kBool: m.bool_value = std::get<bool>(value_); break;
    case ParameterType::kInteger: m.integer_value = std::get<int64_t>(value_); break;
    case ParameterType::kDouble: m.double_value = std::get<double>(value_); break;
    case ParameterType::kString: m.string_value = std::get<std::string>(value_); break;
    case ParameterType::kByteArray: m.byte_array_value = std::get<std::vector<uint8_t>>(value_); break;
    case ParameterType::kBoolArray: m.bool_array_value = std::get<std::vector<bool>>(value_); break;
    case ParameterType::kIntegerArray:
      m.integer_array_value = std::get<std::vector<int64_t>>(value_);
      break;
    case ParameterType::kDoubleArray: m.double_array_value = std::get<std::vector<double>>(value_); break;
    case ParameterType::kStringArray:
      m.string_array_value = std::get<std::vector<std::string>>(value_);
      break;
  }
  return m;
}

ParameterValue ParameterValue::from_msg(const rcl_interfaces::msg::ParameterValue & m)
{
  switch (static_cast<ParameterType>(m.type)) {
    case ParameterType::kNotSet: return {};
    case ParameterType::kBool: return ParameterValue(m.bool_value);
    case ParameterType::kInteger: return ParameterValue(m.integer_value);
    case ParameterType::kDouble: return ParameterValue(m.double_value);
    case ParameterType::kString: return ParameterValue(m.string_value);
    case ParameterType::kByteArray: return ParameterValue(m.byte_array_value);
    case ParameterType::kBoolArray: return ParameterValue(m.bool_array_value);
    case ParameterType::kIntegerArray: return ParameterValue(m.integer_array_value);
    case ParameterType::kDoubleArray: return ParameterValue(m.double_array_value);
    case ParameterType::kStringArray: return ParameterValue(m.string_array_value);
  }
  throw std::invalid_argument("rcl_interfaces/msg/ParameterValue with unknown type " +
          std::to_string(m.type));
}

rcl_interfaces::msg::ParameterDescriptor ParameterDescriptor::to_msg() const
{
  rcl_interfaces::msg::ParameterDescriptor m;
  m.name = name;
  m.type = static_cast<uint8_t>(type);
  m.description = description;
  m.additional_constraints = additional_constraints;
  m.read_only = read_only;
  m.dynamic_typing = dynamic_typing;
  if (integer_range) {
    rcl_interfaces::msg::IntegerRange r;
    r.from_value = integer_range->from_value;
    r.to_value = integer_range->to_value;
    r.step = integer_range->step;
    m.integer_range.push_back(r);
  }
  if (floating_point_range) {
    rcl_interfaces::msg::FloatingPointRange r;
    r.from_value = floating_point_range->from_value;
    r.to_value = floating_point_range->to_value;
    r.step = floating_point_range->step;
    m.floating_point_range.push_back(r);
  }
  return m;
}

rcl_interfaces::msg::Parameter Parameter::to_msg() const
{
  rcl_interfaces::msg::Parameter m;
  m.name = name;
  m.value = value.to_msg();
  return m;
}

Parameter Parameter::from_msg(const rcl_interfaces::msg::Parameter & m)
{
  return Parameter{m.name, ParameterValue::from_msg(m.value)};
}

std::string check_parameter_value(const ParameterDescriptor & d, const ParameterValue & v)
{
  const std::string who = "parameter '" + d.name + "'";
  if (!d.dynamic_typing && d.type != ParameterType::kNotSet && v.type() != d.type) {
    return who + " expects type " + std::string(to_string(d.type)) + ", got " +
           std::string(to_string(v.type())) + (v.type() == ParameterType::kNotSet ? "" :
           " (" + v.to_string() + ")");
  }
  if (d.integer_range && v.type() == ParameterType::kInteger) {
    const auto & r = *d.integer_range;
    const int64_t x = v.get<int64_t>();
    if (x < r.from_value || x > r.to_value) {
      return who + " = " + std::to_string(x) + " is outside [" + std::to_string(r.from_value) +
             ", " + std::to_string(r.to_value) + "]";
    }
    if (r.step != 0 && x != r.to_value &&
      static_cast<uint64_t>(x - r.from_value) % r.step != 0)
    {
      return who + " = " + std::to_string(x) + " is not " + std::to_string(r.from_value) +
             " + k * " + std::to_string(r.step);
    }
  }
  if (d.floating_point_range && v.type() == ParameterType::kDouble) {
    const auto & r = *d.floating_point_range;
    const double x = v.get<double>();
    const double tol = 1e-9 * std::max(1.0, std::abs(r.to_value - r.from_value));
    if (!(x >= r.from_value - tol && x <= r.to_value + tol)) {
      return who + " = " + format_double(x) + " is outside [" + format_double(r.from_value) +
             ", " + format_double(r.to_value) + "]";
    }
    if (r.step != 0 && std::abs(x - r.to_value) > tol) {
      const double k = (x - r.from_value) / r.step;
      if (std::abs(k - std::round(k)) * r.step > tol) {
        return who + " = " + format_double(x) + " is not " + format_double(r.from_value) +
               " + k * " + format_double(r.step);
      }
    }
  }
  return {};
}

}  // namespace mantis
