// Copyright 2026 Mantis developers. Apache-2.0.
#include "random_message.hpp"

#include <limits>
#include <string>

namespace mantis_interfaces::testing
{
namespace
{

DynamicValue random_element(const FieldInfo & f, std::mt19937_64 & rng, const RandomOptions & o)
{
  auto bits = [&rng]() {return rng();};
  switch (f.type) {
    case TypeId::kBool: return DynamicValue(static_cast<bool>(bits() & 1));
    case TypeId::kByte: case TypeId::kChar: case TypeId::kUInt8:
      return DynamicValue::make_uint(bits() & 0xff);
    case TypeId::kInt8: return DynamicValue::make_int(static_cast<int8_t>(bits()));
    case TypeId::kUInt16: return DynamicValue::make_uint(bits() & 0xffff);
    case TypeId::kInt16: return DynamicValue::make_int(static_cast<int16_t>(bits()));
    case TypeId::kUInt32: return DynamicValue::make_uint(bits() & 0xffffffffu);
    case TypeId::kInt32: return DynamicValue::make_int(static_cast<int32_t>(bits()));
    case TypeId::kUInt64: return DynamicValue::make_uint(bits());
    case TypeId::kInt64: return DynamicValue::make_int(static_cast<int64_t>(bits()));
    case TypeId::kFloat32: {
        std::uniform_real_distribution<float> d(-1000.0f, 1000.0f);
        return DynamicValue::make_float(d(rng), true);
      }
    case TypeId::kFloat64: {
        std::uniform_real_distribution<double> d(-1e6, 1e6);
        return DynamicValue::make_float(d(rng));
      }
    case TypeId::kString: {
        std::size_t max_len = o.max_string;
        if (f.string_bound != 0 && f.string_bound < max_len) {max_len = f.string_bound;}
        const std::size_t len = bits() % (max_len + 1);
        std::string s;
        for (std::size_t i = 0; i < len; ++i) {
          s += static_cast<char>(' ' + bits() % 95);
        }
        return DynamicValue(std::move(s));
      }
    case TypeId::kNested:
      return random_value(f.nested(), rng, o);
  }
  return {};
}

}  // namespace

DynamicValue random_value(const TypeInfo & type, std::mt19937_64 & rng, const RandomOptions & o)
{
  DynamicValue out = DynamicValue::make_struct();
  if (type.empty) {return out;}
  for (const FieldInfo & f : type.fields()) {
    if (f.array == ArrayKind::kNone) {
      out.add_member(std::string(f.name), random_element(f, rng, o));
      continue;
    }
    const bool bytes = f.type == TypeId::kUInt8 || f.type == TypeId::kByte ||
      f.type == TypeId::kChar;
    std::size_t n = f.array_size;
    if (f.array != ArrayKind::kFixed) {
      std::size_t max_n = bytes ? o.max_bytes : o.max_sequence;
      if (f.array == ArrayKind::kBoundedSequence && f.array_size < max_n) {max_n = f.array_size;}
      n = rng() % (max_n + 1);
    }
    if (bytes) {
      std::vector<uint8_t> data(n);
      for (auto & b : data) {b = static_cast<uint8_t>(rng());}
      out.add_member(std::string(f.name), DynamicValue::from_bytes(data.data(), data.size()));
      continue;
    }
    DynamicValue arr = DynamicValue::make_array();
    for (std::size_t i = 0; i < n; ++i) {
      arr.push_back(random_element(f, rng, o));
    }
    out.add_member(std::string(f.name), std::move(arr));
  }
  return out;
}

}  // namespace mantis_interfaces::testing
