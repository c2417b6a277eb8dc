// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_interfaces/dynamic.hpp"

#include <charconv>
#include <cmath>
#include <cstdio>
#include <limits>
#include <stdexcept>
#include <string>

#include "mantis_interfaces/cdr.hpp"
#include "mantis_interfaces/serialization.hpp"

namespace mantis_interfaces
{

const DynamicValue * DynamicValue::find(std::string_view name) const
{
  if (!is_struct()) {return nullptr;}
  for (const auto & [key, value] : as_struct()) {
    if (key == name) {return &value;}
  }
  return nullptr;
}

const DynamicValue * DynamicValue::find_path(std::string_view path) const
{
  const DynamicValue * cur = this;
  while (cur != nullptr && !path.empty()) {
    const auto dot = path.find('.');
    const std::string_view part = path.substr(0, dot);
    path = dot == std::string_view::npos ? std::string_view{} : path.substr(dot + 1);
    if (cur->is_struct()) {
      cur = cur->find(part);
      continue;
    }
    std::size_t index = 0;
    auto [p, ec] = std::from_chars(part.data(), part.data() + part.size(), index);
    if (ec != std::errc{} || p != part.data() + part.size()) {return nullptr;}
    if (cur->is_array()) {
      cur = index < cur->as_array().size() ? &cur->as_array()[index] : nullptr;
    } else {
      return nullptr;   // byte arrays and scalars have no members
    }
  }
  return cur;
}

// ------------------------------------------------------------------------------------ decode
namespace
{

template<class T>
bool read_primitive(CdrReader & r, DynamicValue & out)
{
  T v{};
  if (!r.get(v)) {return false;}
  out = DynamicValue::from_primitive(v);
  return true;
}

bool read_element(CdrReader & r, const FieldInfo & f, DynamicValue & out, int depth);

bool read_struct(CdrReader & r, const TypeInfo & type, DynamicValue & out, int depth)
{
  if (depth > 64) {return r.fail("nesting deeper than 64 levels");}
  out = DynamicValue::make_struct();
  if (type.empty) {
    uint8_t placeholder = 0;
    return r.get(placeholder);
  }
  for (const FieldInfo & f : type.fields()) {
    DynamicValue & value = out.add_member(std::string(f.name), DynamicValue{});
    bool ok = true;
    if (f.array == ArrayKind::kNone) {
      ok = read_element(r, f, value, depth);
    } else {
      uint32_t n = f.array_size;
      if (f.array != ArrayKind::kFixed) {
        const std::size_t min_size = f.type == TypeId::kString ? 5 :
          (f.type == TypeId::kNested ? 1 : primitive_size(f.type));
        ok = r.get_length(n, min_size, f.array == ArrayKind::kBoundedSequence ? f.array_size : 0);
      }
      const bool bytes = f.type == TypeId::kUInt8 || f.type == TypeId::kByte ||
        f.type == TypeId::kChar;
      if (ok && bytes) {
        std::vector<uint8_t> data(n);
        ok = r.get_array(data.data(), n);
        value = DynamicValue::from_bytes(data.data(), data.size());
      } else if (ok) {
        value = DynamicValue::make_array();
        value.reserve(n);
        for (uint32_t i = 0; i < n && ok; ++i) {
          ok = read_element(r, f, value.push_back(DynamicValue{}), depth);
        }
      }
    }
    if (!ok) {return r.fail_in(f.name);}
  }
  return true;
}

bool read_element(CdrReader & r, const FieldInfo & f, DynamicValue & out, int depth)
{
  switch (f.type) {
    case TypeId::kBool: {
        bool b = false;
        if (!r.get_bool(b)) {return false;}
        out = DynamicValue(b);
        return true;
      }
    case TypeId::kByte: case TypeId::kChar: case TypeId::kUInt8:
      return read_primitive<uint8_t>(r, out);
    case TypeId::kInt8: return read_primitive<int8_t>(r, out);
    case TypeId::kInt16: return read_primitive<int16_t>(r, out);
    case TypeId::kUInt16: return read_primitive<uint16_t>(r, out);
    case TypeId::kInt32: return read_primitive<int32_t>(r, out);
    case TypeId::kUInt32: return read_primitive<uint32_t>(r, out);
    case TypeId::kInt64: return read_primitive<int64_t>(r, out);
    case TypeId::kUInt64: return read_primitive<uint64_t>(r, out);
    case TypeId::kFloat32: return read_primitive<float>(r, out);
    case TypeId::kFloat64: return read_primitive<double>(r, out);
    case TypeId::kString: {
        std::string s;
        if (!r.get_string(s, f.string_bound)) {return false;}
        out = DynamicValue(std::move(s));
        return true;
      }
    case TypeId::kNested:
      return read_struct(r, f.nested(), out, depth + 1);
  }
  return r.fail("unknown field type");
}

}  // namespace

Status decode_dynamic(
  const TypeInfo & type, const uint8_t * data, std::size_t size, DynamicValue & out)
{
  bool swap = false;
  if (Status st = check_encapsulation(data, size, swap); !st.ok()) {
    return Status::error(std::string(type.ros_name) + ": " + st.message());
  }
  CdrReader r(data + kEncapsulationHeaderSize, size - kEncapsulationHeaderSize, swap);
  if (!read_struct(r, type, out, 0)) {
    return reader_error(type, r);
  }
  return {};
}

// ------------------------------------------------------------------------------------ encode
namespace
{

struct Encoder
{
  std::vector<uint8_t> & buf;
  std::string error;
  std::vector<std::string_view> path;

  std::size_t pos() const { return buf.size() - kEncapsulationHeaderSize; }
  void align(std::size_t a)
  {
    while (pos() % a != 0) {buf.push_back(0);}
  }
  template<class T>
  void put(T v)
  {
    align(sizeof(T));
    const auto * p = reinterpret_cast<const uint8_t *>(&v);
    buf.insert(buf.end(), p, p + sizeof(T));
  }

  bool fail(std::string what)
  {
    if (error.empty()) {
      std::string where;
      for (auto part : path) {
        if (!where.empty()) {where += '.';}
        where += part;
      }
      error = (where.empty() ? std::string() : "field '" + where + "': ") + what;
    }
    return false;
  }

  // A scalar as a number, accepting strings ("12", "0x1f", "true", "1.5e3").
  bool integer(const DynamicValue * v, std::string_view literal, bool is_signed, int64_t & si,
    uint64_t & ui)
  {
    std::string text;
    if (v == nullptr) {
      text = literal.empty() ? "0" : std::string(literal);
    } else if (v->kind() == DynamicValue::Kind::kInt) {
      si = v->as_int();
      ui = static_cast<uint64_t>(si);
      return is_signed || si >= 0 || fail("negative value for an unsigned field");
    } else if (v->kind() == DynamicValue::Kind::kUInt) {
      ui = v->as_uint();
      si = static_cast<int64_t>(ui);
      return !is_signed || ui <= static_cast<uint64_t>(std::numeric_limits<int64_t>::max()) ||
             fail("value out of range");
    } else if (v->kind() == DynamicValue::Kind::kBool) {
      si = v->as_bool() ? 1 : 0;
      ui = static_cast<uint64_t>(si);
      return true;
    } else if (v->kind() == DynamicValue::Kind::kString) {
      text = v->as_string();
    } else {
      return fail("expected an integer");
    }
    try {
      std::size_t used = 0;
      if (is_signed) {
        si = std::stoll(text, &used, 0);
        ui = static_cast<uint64_t>(si);
      } else {
        if (!text.empty() && text[0] == '-') {return fail("negative value for an unsigned field");}
        ui = std::stoull(text, &used, 0);
        si = static_cast<int64_t>(ui);
      }
      if (used != text.size()) {return fail("'" + text + "' is not an integer");}
    } catch (const std::invalid_argument &) {
      return fail("'" + text + "' is not an integer");
    } catch (const std::out_of_range &) {
      return fail("'" + text + "' is out of range");
    }
    return true;
  }

  bool floating(const DynamicValue * v, std::string_view literal, double & d)
  {
    std::string text;
    if (v == nullptr) {
      text = literal.empty() ? "0" : std::string(literal);
    } else if (v->kind() == DynamicValue::Kind::kFloat) {
      d = v->as_float();
      return true;
    } else if (v->kind() == DynamicValue::Kind::kInt) {
      d = static_cast<double>(v->as_int());
      return true;
    } else if (v->kind() == DynamicValue::Kind::kUInt) {
      d = static_cast<double>(v->as_uint());
      return true;
    } else if (v->kind() == DynamicValue::Kind::kString) {
      text = v->as_string();
    } else {
      return fail("expected a number");
    }
    if (text == ".nan" || text == "nan" || text == "NaN") {
      d = std::numeric_limits<double>::quiet_NaN();
      return true;
    }
    if (text == ".inf" || text == "inf") {d = std::numeric_limits<double>::infinity(); return true;}
    if (text == "-.inf" || text == "-inf") {
      d = -std::numeric_limits<double>::infinity();
      return true;
    }
    try {
      std::size_t used = 0;
      d = std::stod(text, &used);
      if (used != text.size()) {return fail("'" + text + "' is not a number");}
    } catch (const std::invalid_argument &) {
      return fail("'" + text + "' is not a number");
    } catch (const std::out_of_range &) {
      return fail("'" + text + "' is out of range");
    }
    return true;
  }

  template<class T>
  bool put_int(const DynamicValue * v, std::string_view literal)
  {
    int64_t si = 0;
    uint64_t ui = 0;
    if (!integer(v, literal, std::is_signed_v<T>, si, ui)) {return false;}
    if constexpr (std::is_signed_v<T>) {
      if (si < std::numeric_limits<T>::min() || si > std::numeric_limits<T>::max()) {
        return fail(std::to_string(si) + " is out of range for this field");
      }
      put(static_cast<T>(si));
    } else {
      if (ui > std::numeric_limits<T>::max()) {
        return fail(std::to_string(ui) + " is out of range for this field");
      }
      put(static_cast<T>(ui));
    }
    return true;
  }

  bool element(const FieldInfo & f, const DynamicValue * v, std::string_view literal, int depth)
  {
    switch (f.type) {
      case TypeId::kBool: {
          bool b = false;
          if (v == nullptr) {
            b = literal == "true" || literal == "True" || literal == "1";
          } else if (v->kind() == DynamicValue::Kind::kBool) {
            b = v->as_bool();
          } else if (v->kind() == DynamicValue::Kind::kString) {
            const std::string & s = v->as_string();
            if (s == "true" || s == "True" || s == "1") {
              b = true;
            } else if (s == "false" || s == "False" || s == "0") {
              b = false;
            } else {
              return fail("'" + s + "' is not a bool");
            }
          } else if (v->kind() == DynamicValue::Kind::kInt || v->kind() == DynamicValue::Kind::kUInt) {
            b = v->kind() == DynamicValue::Kind::kInt ? v->as_int() != 0 : v->as_uint() != 0;
          } else {
            return fail("expected a bool");
          }
          put<uint8_t>(b ? 1 : 0);
          return true;
        }
      case TypeId::kByte: case TypeId::kChar: case TypeId::kUInt8:
        return put_int<uint8_t>(v, literal);
      case TypeId::kInt8: return put_int<int8_t>(v, literal);
      case TypeId::kInt16: return put_int<int16_t>(v, literal);
      case TypeId::kUInt16: return put_int<uint16_t>(v, literal);
      case TypeId::kInt32: return put_int<int32_t>(v, literal);
      case TypeId::kUInt32: return put_int<uint32_t>(v, literal);
      case TypeId::kInt64: return put_int<int64_t>(v, literal);
      case TypeId::kUInt64: return put_int<uint64_t>(v, literal);
      case TypeId::kFloat32: case TypeId::kFloat64: {
          double d = 0;
          if (!floating(v, literal, d)) {return false;}
          if (f.type == TypeId::kFloat32) {
            put(static_cast<float>(d));
          } else {
            put(d);
          }
          return true;
        }
      case TypeId::kString: {
          std::string s;
          if (v == nullptr) {
            s = std::string(literal);
            if (s.size() >= 2 && (s.front() == '"' || s.front() == '\'') && s.back() == s.front()) {
              s = s.substr(1, s.size() - 2);
            }
          } else if (v->kind() == DynamicValue::Kind::kString) {
            s = v->as_string();
          } else {
            return fail("expected a string");
          }
          if (f.string_bound != 0 && s.size() > f.string_bound) {
            return fail("string longer than its bound " + std::to_string(f.string_bound));
          }
          put<uint32_t>(static_cast<uint32_t>(s.size() + 1));
          buf.insert(buf.end(), s.begin(), s.end());
          buf.push_back(0);
          return true;
        }
      case TypeId::kNested:
        return structure(f.nested(), v, depth + 1);
    }
    return fail("unknown field type");
  }

  bool structure(const TypeInfo & type, const DynamicValue * v, int depth)
  {
    if (depth > 64) {return fail("nesting deeper than 64 levels");}
    if (v != nullptr && !v->is_struct()) {
      return fail("expected a mapping for " + std::string(type.ros_name));
    }
    if (type.empty) {
      put<uint8_t>(0);
      return true;
    }
    if (v != nullptr) {
      for (const auto & [key, value] : v->as_struct()) {
        bool known = false;
        for (const FieldInfo & f : type.fields()) {
          known = known || f.name == key;
        }
        if (!known) {
          return fail("unknown field '" + key + "' in " + std::string(type.ros_name));
        }
      }
    }
    for (const FieldInfo & f : type.fields()) {
      path.push_back(f.name);
      const DynamicValue * member = v == nullptr ? nullptr : v->find(f.name);
      if (!field(f, member, depth)) {return false;}
      path.pop_back();
    }
    return true;
  }

  bool field(const FieldInfo & f, const DynamicValue * v, int depth)
  {
    if (f.array == ArrayKind::kNone) {
      return element(f, v, f.default_value, depth);
    }
    // Arrays: given as a list, as bytes, or absent (default literal "[a, b]" or empty).
    std::vector<DynamicValue> parsed_default;
    const DynamicValue::Array * items = nullptr;
    const DynamicValue::Bytes * bytes = nullptr;
    if (v == nullptr) {
      std::string_view lit = f.default_value;
      if (!lit.empty()) {
        if (lit.front() != '[' || lit.back() != ']') {return fail("bad array default");}
        std::string inner(lit.substr(1, lit.size() - 2));
        std::size_t start = 0;
        while (start < inner.size()) {
          std::size_t comma = inner.find(',', start);
          if (comma == std::string::npos) {comma = inner.size();}
          std::string item = inner.substr(start, comma - start);
          const auto b = item.find_first_not_of(' ');
          const auto e = item.find_last_not_of(' ');
          if (b != std::string::npos) {parsed_default.emplace_back(item.substr(b, e - b + 1));}
          start = comma + 1;
        }
      }
      items = &parsed_default;
    } else if (v->kind() == DynamicValue::Kind::kArray) {
      items = &v->as_array();
    } else if (v->kind() == DynamicValue::Kind::kBytes) {
      bytes = &v->as_bytes();
    } else {
      return fail("expected a list");
    }
    const std::size_t n = items ? items->size() : bytes->size();
    if (f.array == ArrayKind::kFixed) {
      if (n != f.array_size && !(v == nullptr && n == 0)) {
        return fail("expected " + std::to_string(f.array_size) + " elements, got " +
                 std::to_string(n));
      }
    } else {
      if (f.array == ArrayKind::kBoundedSequence && n > f.array_size) {
        return fail("sequence longer than its bound " + std::to_string(f.array_size));
      }
      put<uint32_t>(static_cast<uint32_t>(n));
    }
    const std::size_t count = f.array == ArrayKind::kFixed ? f.array_size : n;
    for (std::size_t i = 0; i < count; ++i) {
      if (bytes != nullptr) {
        if (f.type != TypeId::kUInt8 && f.type != TypeId::kByte && f.type != TypeId::kChar) {
          return fail("byte data given for a non-byte array");
        }
        buf.push_back((*bytes)[i]);
        continue;
      }
      const DynamicValue * item = i < n ? &(*items)[i] : nullptr;
      if (!element(f, item, {}, depth)) {return false;}
    }
    return true;
  }
};

}  // namespace

Status encode_dynamic(const TypeInfo & type, const DynamicValue & in, std::vector<uint8_t> & out)
{
  out.assign({0x00, kCdrLittleEndian, 0x00, 0x00});
  Encoder enc{out, {}, {}};
  if (!enc.structure(type, &in, 0)) {
    return Status::error(std::string(type.ros_name) + ": " + enc.error);
  }
  return {};
}

// ---------------------------------------------------------------------------------- printing
namespace
{

std::string format_float(double d, bool single)
{
  if (std::isnan(d)) {return ".nan";}
  if (std::isinf(d)) {return d > 0 ? ".inf" : "-.inf";}
  char buf[64];
  // Shortest text that reads back to the same value (float32 values print as float32).
  if (single) {
    auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), static_cast<float>(d));
    (void)ec;
    std::string s(buf, p);
    if (s.find_first_of(".e") == std::string::npos) {s += ".0";}
    return s;
  }
  auto [p, ec] = std::to_chars(buf, buf + sizeof(buf), d);
  (void)ec;
  std::string s(buf, p);
  if (s.find_first_of(".e") == std::string::npos) {s += ".0";}
  return s;
}

std::string quote_yaml(const std::string & s)
{
  bool plain = !s.empty();
  for (char c : s) {
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == '.' ||
      c == '-' || c == ' '))
    {
      plain = false;
    }
  }
  if (plain && (s.front() == ' ' || s.back() == ' ' || s.front() == '-')) {plain = false;}
  if (plain) {
    // Strings that would read back as numbers or bools are quoted, as ros2 echo does.
    char * end = nullptr;
    std::strtod(s.c_str(), &end);
    if (end == s.c_str() + s.size()) {plain = false;}
    if (s == "true" || s == "false" || s == "null" || s == "True" || s == "False") {plain = false;}
  }
  if (plain) {return s;}
  std::string out = "'";
  for (char c : s) {
    if (c == '\'') {out += "''";} else {out += c;}
  }
  return out + "'";
}

std::string scalar_text(const DynamicValue & v)
{
  switch (v.kind()) {
    case DynamicValue::Kind::kNull: return "null";
    case DynamicValue::Kind::kBool: return v.as_bool() ? "true" : "false";
    case DynamicValue::Kind::kInt: return std::to_string(v.as_int());
    case DynamicValue::Kind::kUInt: return std::to_string(v.as_uint());
    case DynamicValue::Kind::kFloat: return format_float(v.as_float(), v.is_single_precision());
    case DynamicValue::Kind::kString: return quote_yaml(v.as_string());
    default: return {};
  }
}

bool is_scalar(const DynamicValue & v)
{
  return v.kind() != DynamicValue::Kind::kArray && v.kind() != DynamicValue::Kind::kStruct &&
         v.kind() != DynamicValue::Kind::kBytes;
}

void yaml_value(const DynamicValue & v, const YamlOptions & o, int indent, std::string & out);

void yaml_sequence_items(
  const DynamicValue & v, const YamlOptions & o, int indent, std::string & out)
{
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  std::size_t n = v.kind() == DynamicValue::Kind::kBytes ? v.as_bytes().size() :
    v.as_array().size();
  const bool truncated = o.truncate_length > 0 && n > o.truncate_length;
  if (truncated) {n = o.truncate_length;}
  for (std::size_t i = 0; i < n; ++i) {
    out += pad + "- ";
    if (v.kind() == DynamicValue::Kind::kBytes) {
      out += std::to_string(v.as_bytes()[i]) + "\n";
      continue;
    }
    const DynamicValue & item = v.as_array()[i];
    if (is_scalar(item)) {
      out += scalar_text(item) + "\n";
    } else if (item.is_struct() && !item.as_struct().empty()) {
      // First member on the dash line, the rest indented under it.
      std::string inner;
      yaml_value(item, o, indent + 2, inner);
      out += inner.substr(static_cast<std::size_t>(indent) + 2);
    } else {
      out += "\n";
      yaml_value(item, o, indent + 2, out);
    }
  }
  if (truncated) {out += pad + "- '...'\n";}
}

void yaml_value(const DynamicValue & v, const YamlOptions & o, int indent, std::string & out)
{
  const std::string pad(static_cast<std::size_t>(indent), ' ');
  if (!v.is_struct()) {
    out += pad + scalar_text(v) + "\n";
    return;
  }
  for (const auto & [key, member] : v.as_struct()) {
    out += pad + key + ":";
    if (member.kind() == DynamicValue::Kind::kString && o.no_str) {
      out += " '<string length: <" + std::to_string(member.as_string().size()) + ">>'\n";
    } else if (member.kind() == DynamicValue::Kind::kString && o.truncate_length > 0 &&
      member.as_string().size() > o.truncate_length)
    {
      out += " " + quote_yaml(member.as_string().substr(0, o.truncate_length) + "...") + "\n";
    } else if (is_scalar(member)) {
      out += " " + scalar_text(member) + "\n";
    } else if (member.is_struct()) {
      out += "\n";
      yaml_value(member, o, indent + 2, out);
    } else {
      const std::size_t n = member.kind() == DynamicValue::Kind::kBytes ?
        member.as_bytes().size() : member.as_array().size();
      if (o.no_arr) {
        out += " '<sequence length: " + std::to_string(n) + ">'\n";
      } else if (n == 0) {
        out += " []\n";
      } else {
        out += "\n";
        yaml_sequence_items(member, o, indent, out);
      }
    }
  }
}

void json_string(const std::string & s, std::string & out)
{
  out += '"';
  for (unsigned char c : s) {
    switch (c) {
      case '"': out += "\\\""; break;
      case '\\': out += "\\\\"; break;
      case '\n': out += "\\n"; break;
      case '\r': out += "\\r"; break;
      case '\t': out += "\\t"; break;
      default:
        if (c < 0x20) {
          char buf[8];
          std::snprintf(buf, sizeof(buf), "\\u%04x", c);
          out += buf;
        } else {
          out += static_cast<char>(c);
        }
    }
  }
  out += '"';
}

void json_value(const DynamicValue & v, std::string & out)
{
  switch (v.kind()) {
    case DynamicValue::Kind::kNull: out += "null"; return;
    case DynamicValue::Kind::kBool: out += v.as_bool() ? "true" : "false"; return;
    case DynamicValue::Kind::kInt: out += std::to_string(v.as_int()); return;
    case DynamicValue::Kind::kUInt: out += std::to_string(v.as_uint()); return;
    case DynamicValue::Kind::kFloat: {
        const double d = v.as_float();
        if (!std::isfinite(d)) {out += "null"; return;}
        char buf[64];
        auto [p, ec] = v.is_single_precision() ?
          std::to_chars(buf, buf + sizeof(buf), static_cast<float>(d)) :
          std::to_chars(buf, buf + sizeof(buf), d);
        (void)ec;
        out.append(buf, p);
        return;
      }
    case DynamicValue::Kind::kString: json_string(v.as_string(), out); return;
    case DynamicValue::Kind::kBytes: {
        out += '[';
        bool first = true;
        for (uint8_t b : v.as_bytes()) {
          if (!first) {out += ',';}
          first = false;
          out += std::to_string(b);
        }
        out += ']';
        return;
      }
    case DynamicValue::Kind::kArray: {
        out += '[';
        bool first = true;
        for (const auto & item : v.as_array()) {
          if (!first) {out += ',';}
          first = false;
          json_value(item, out);
        }
        out += ']';
        return;
      }
    case DynamicValue::Kind::kStruct: {
        out += '{';
        bool first = true;
        for (const auto & [key, member] : v.as_struct()) {
          if (!first) {out += ',';}
          first = false;
          json_string(key, out);
          out += ':';
          json_value(member, out);
        }
        out += '}';
        return;
      }
  }
}

}  // namespace

std::string to_yaml(const DynamicValue & v, const YamlOptions & opts)
{
  std::string out;
  yaml_value(v, opts, 0, out);
  return out;
}

std::string to_json(const DynamicValue & v)
{
  std::string out;
  json_value(v, out);
  return out;
}

}  // namespace mantis_interfaces
