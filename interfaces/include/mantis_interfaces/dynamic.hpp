// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INTERFACES__DYNAMIC_HPP_
#define MANTIS_INTERFACES__DYNAMIC_HPP_

/// @file
/// A message as a tree of values, for tools that know a type only by name (echo, pub, bags):
/// decode CDR into a tree with a TypeInfo, print it as YAML (ros2 topic echo style) or JSON,
/// and encode a tree (e.g. parsed from YAML) back into CDR.

#include <cstddef>
#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

#include "mantis_interfaces/status.hpp"
#include "mantis_interfaces/type_info.hpp"

namespace mantis_interfaces
{

class DynamicValue
{
public:
  enum class Kind { kNull, kBool, kInt, kUInt, kFloat, kString, kBytes, kArray, kStruct };
  using Array = std::vector<DynamicValue>;
  using Member = std::pair<std::string, DynamicValue>;
  using Struct = std::vector<Member>;
  using Bytes = std::vector<uint8_t>;

  DynamicValue() = default;
  explicit DynamicValue(bool b) : value_(b) {}
  explicit DynamicValue(std::string s) : value_(std::move(s)) {}
  explicit DynamicValue(const char * s) : value_(std::string(s)) {}

  static DynamicValue make_int(int64_t v) { DynamicValue d; d.value_ = v; return d; }
  static DynamicValue make_uint(uint64_t v) { DynamicValue d; d.value_ = v; return d; }
  static DynamicValue make_float(double v, bool single = false)
  {
    DynamicValue d; d.value_ = v; d.single_ = single; return d;
  }
  static DynamicValue make_array() { DynamicValue d; d.value_ = Array{}; return d; }
  static DynamicValue make_struct() { DynamicValue d; d.value_ = Struct{}; return d; }
  static DynamicValue from_bytes(const uint8_t * data, std::size_t n)
  {
    DynamicValue d; d.value_ = Bytes(data, data + n); return d;
  }
  template<class T>
  static DynamicValue from_primitive(T v)
  {
    if constexpr (std::is_same_v<T, bool>) {
      return DynamicValue(v);
    } else if constexpr (std::is_floating_point_v<T>) {
      return make_float(v, sizeof(T) == 4);
    } else if constexpr (std::is_signed_v<T>) {
      return make_int(v);
    } else {
      return make_uint(v);
    }
  }

  Kind kind() const { return static_cast<Kind>(value_.index()); }
  bool is_struct() const { return kind() == Kind::kStruct; }
  bool is_array() const { return kind() == Kind::kArray; }

  bool as_bool() const { return std::get<bool>(value_); }
  int64_t as_int() const { return std::get<int64_t>(value_); }
  uint64_t as_uint() const { return std::get<uint64_t>(value_); }
  double as_float() const { return std::get<double>(value_); }
  bool is_single_precision() const { return single_; }
  const std::string & as_string() const { return std::get<std::string>(value_); }
  const Bytes & as_bytes() const { return std::get<Bytes>(value_); }
  const Array & as_array() const { return std::get<Array>(value_); }
  Array & as_array() { return std::get<Array>(value_); }
  const Struct & as_struct() const { return std::get<Struct>(value_); }
  Struct & as_struct() { return std::get<Struct>(value_); }

  /// Appends a member to a struct value and returns it.
  DynamicValue & add_member(std::string name, DynamicValue v)
  {
    auto & s = as_struct();
    s.emplace_back(std::move(name), std::move(v));
    return s.back().second;
  }
  /// Member by name, or nullptr.
  const DynamicValue * find(std::string_view name) const;
  /// Member by dotted path ("header.stamp.sec", "points.3.x"), or nullptr.
  const DynamicValue * find_path(std::string_view path) const;

  void reserve(std::size_t n) { as_array().reserve(n); }
  DynamicValue & push_back(DynamicValue v)
  {
    auto & a = as_array();
    a.push_back(std::move(v));
    return a.back();
  }

  bool operator==(const DynamicValue & o) const = default;

private:
  std::variant<std::monostate, bool, int64_t, uint64_t, double, std::string, Bytes, Array,
    Struct> value_;
  bool single_ = false;
};

/// Decodes a serialised sample (with encapsulation header) of the given type.
Status decode_dynamic(
  const TypeInfo & type, const uint8_t * data, std::size_t size, DynamicValue & out);

/// Encodes a tree as a serialised sample of the given type (with encapsulation header).
/// Missing members take the .msg default (or zero); scalars may be given as strings, which
/// are parsed for the field's type. Wrong shapes or out-of-range values are errors naming
/// the field path.
Status encode_dynamic(const TypeInfo & type, const DynamicValue & in, std::vector<uint8_t> & out);

struct YamlOptions
{
  bool no_arr = false;            ///< print "<sequence type: T, length: N>" instead of arrays
  bool no_str = false;            ///< likewise for strings
  std::size_t truncate_length = 128;  ///< arrays/strings longer than this are cut ("...")
  bool flow_style = false;
};

/// ros2 topic echo style YAML (without the trailing "---").
std::string to_yaml(const DynamicValue & v, const YamlOptions & opts = {});
/// Compact JSON (int64/uint64 as numbers; non-finite floats as null).
std::string to_json(const DynamicValue & v);

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__DYNAMIC_HPP_
