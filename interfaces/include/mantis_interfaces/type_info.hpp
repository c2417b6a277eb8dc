// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INTERFACES__TYPE_INFO_HPP_
#define MANTIS_INTERFACES__TYPE_INFO_HPP_

#include <cstddef>
#include <cstdint>
#include <span>
#include <string_view>

namespace mantis_interfaces
{

/// Element type of a field, as in the .msg grammar.
enum class TypeId : uint8_t
{
  kBool, kByte, kChar, kFloat32, kFloat64, kInt8, kUInt8, kInt16, kUInt16, kInt32, kUInt32,
  kInt64, kUInt64, kString, kNested
};

enum class ArrayKind : uint8_t { kNone, kFixed, kSequence, kBoundedSequence };

/// Size in bytes of a primitive element (0 for strings and nested types).
std::size_t primitive_size(TypeId id);
/// The .msg spelling of a primitive ("float64"); "string" and "nested" otherwise.
std::string_view type_id_name(TypeId id);

struct TypeInfo;

/// One field of a message, for the dynamic (by-name) codec.
struct FieldInfo
{
  std::string_view name;
  TypeId type;
  const TypeInfo & (*nested)();   ///< set for TypeId::kNested
  ArrayKind array;
  uint32_t array_size;            ///< fixed size, or the upper bound of a bounded sequence
  uint32_t string_bound;          ///< 0 = unbounded
  std::string_view default_value; ///< literal from the .msg file, empty if none
};

/// Metadata of a generated message type.
struct TypeInfo
{
  std::string_view ros_name;      ///< sensor_msgs/msg/Image
  std::string_view dds_name;      ///< sensor_msgs::msg::dds_::Image_
  std::string_view short_name;    ///< sensor_msgs/Image (as ros2msg dependencies name it)
  std::string_view schema;        ///< ros2msg text: definition + dependencies (MCAP ros2 profile)
  std::string_view definition;    ///< the type's own .msg text
  bool fixed_size;                ///< no strings or sequences anywhere inside
  bool empty;                     ///< no fields in the .msg (one placeholder byte on the wire)
  const FieldInfo * field_data;
  std::size_t field_count;

  std::span<const FieldInfo> fields() const { return {field_data, field_count}; }
};

/// Metadata of a generated service type.
struct ServiceInfo
{
  std::string_view ros_name;      ///< composition_interfaces/srv/LoadNode
  std::string_view dds_prefix;    ///< composition_interfaces::srv::dds_::LoadNode_
  const TypeInfo * request;
  const TypeInfo * response;
  std::string_view schema;        ///< delimiter + "SRV: pkg/srv/Name" + the .srv text
};

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__TYPE_INFO_HPP_
