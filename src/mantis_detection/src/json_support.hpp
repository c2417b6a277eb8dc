// Reading and writing the detection JSON files (dataset_io.cpp, scene_dataset.cpp): field access
// with errors that name the file, the entry and the field; numbers and strings as JSON text.
// Internal to the library.
#pragma once

#include <cmath>
#include <cstdio>
#include <stdexcept>
#include <string>

#include <yaml-cpp/yaml.h>

namespace mantis::detection::json
{

/// Throws std::invalid_argument "'PATH' WHERE: WHAT".
[[noreturn]] inline void bad(const std::string & path, const std::string & where, const std::string & what)
{
  throw std::invalid_argument("'" + path + "' " + where + ": " + what);
}

/// Field `key` of `n` as T; a missing field or one of another type is an error naming it.
template<typename T>
T get(const YAML::Node & n, const char * key, const std::string & path, const std::string & where,
  const char * expected)
{
  if (!n[key]) {
    bad(path, where, std::string("missing field '") + key + "' (" + expected + ")");
  }
  try {
    return n[key].as<T>();
  } catch (const YAML::Exception &) {
    bad(path, where, std::string("field '") + key + "' must be " + expected);
  }
}

/// A finite number with `digits` significant digits; null otherwise.
inline std::string number(double v, int digits)
{
  if (!std::isfinite(v)) {
    return "null";
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%.*g", digits, v);
  return buf;
}

/// `s` as a JSON string literal.
inline std::string quoted(const std::string & s)
{
  std::string o = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') {
      o += '\\';
      o += c;
    } else if (static_cast<unsigned char>(c) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof(buf), "\\u%04x", c);
      o += buf;
    } else {
      o += c;
    }
  }
  return o + "\"";
}

}  // namespace mantis::detection::json
