// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_runtime/parameter_yaml.hpp"

#include <yaml-cpp/yaml.h>

#include <fstream>
#include <regex>
#include <sstream>

namespace mantis
{
namespace
{

std::vector<std::string> split(const std::string & s)
{
  std::vector<std::string> out;
  std::string cur;
  for (char c : s) {
    if (c == '/') {
      if (!cur.empty()) {out.push_back(cur);}
      cur.clear();
    } else {
      cur += c;
    }
  }
  if (!cur.empty()) {out.push_back(cur);}
  return out;
}

bool glob_tokens(const std::vector<std::string> & p, std::size_t i,
  const std::vector<std::string> & n, std::size_t j)
{
  if (i == p.size()) {return j == n.size();}
  if (p[i] == "**") {
    for (std::size_t k = j; k <= n.size(); ++k) {
      if (glob_tokens(p, i + 1, n, k)) {return true;}
    }
    return false;
  }
  if (j == n.size()) {return false;}
  if (p[i] == "*" || p[i] == n[j]) {return glob_tokens(p, i + 1, n, j + 1);}
  return false;
}

enum class Scalar { kBool, kInteger, kDouble, kString };

Scalar classify(const YAML::Node & node, bool & b, int64_t & i, double & d)
{
  const std::string & text = node.Scalar();
  if (node.Tag() == "!") {return Scalar::kString;}   // quoted
  static const std::regex kTrue("true|True|TRUE");
  static const std::regex kFalse("false|False|FALSE");
  static const std::regex kInt("[-+]?(0|[1-9][0-9]*|0x[0-9a-fA-F]+|0o[0-7]+)");
  static const std::regex kFloat(
    "[-+]?(\\.[0-9]+|[0-9]+(\\.[0-9]*)?)([eE][-+]?[0-9]+)?|[-+]?\\.(inf|Inf|INF)|\\.(nan|NaN|NAN)");
  if (std::regex_match(text, kTrue)) {b = true; return Scalar::kBool;}
  if (std::regex_match(text, kFalse)) {b = false; return Scalar::kBool;}
  if (std::regex_match(text, kInt)) {
    try {
      std::string t = text;
      int base = 10;
      if (t.find("0o") != std::string::npos) {t.erase(t.find("0o"), 2); base = 8;}
      i = std::stoll(t, nullptr, base == 8 ? 8 : 0);
      return Scalar::kInteger;
    } catch (const std::exception &) {
      return Scalar::kString;   // too large for int64: keep the text
    }
  }
  if (std::regex_match(text, kFloat)) {
    d = node.as<double>();
    return Scalar::kDouble;
  }
  return Scalar::kString;
}

std::string where(const std::string & origin, const YAML::Node & node)
{
  return origin + ":" + std::to_string(node.Mark().line + 1);
}

ParameterValue to_value(const YAML::Node & node, const std::string & origin, const std::string & key)
{
  const std::string at = where(origin, node) + ": parameter '" + key + "'";
  if (node.IsScalar()) {
    bool b = false;
    int64_t i = 0;
    double d = 0;
    switch (classify(node, b, i, d)) {
      case Scalar::kBool: return ParameterValue(b);
      case Scalar::kInteger: return ParameterValue(i);
      case Scalar::kDouble: return ParameterValue(d);
      case Scalar::kString: return ParameterValue(node.Scalar());
    }
  }
  if (node.IsNull()) {
    throw ParameterFileError(at + ": has no value (null is not a parameter value)");
  }
  if (node.IsSequence()) {
    if (node.size() == 0) {
      throw ParameterFileError(at + ": empty array (its type cannot be inferred)");
    }
    std::vector<Scalar> kinds;
    std::vector<bool> bools;
    std::vector<int64_t> ints;
    std::vector<double> doubles;
    std::vector<std::string> strings;
    for (const YAML::Node & item : node) {
      if (!item.IsScalar()) {
        throw ParameterFileError(at + ": arrays may hold only scalars");
      }
      bool b = false;
      int64_t i = 0;
      double d = 0;
      const Scalar k = classify(item, b, i, d);
      kinds.push_back(k);
      bools.push_back(b);
      ints.push_back(i);
      doubles.push_back(k == Scalar::kInteger ? static_cast<double>(i) : d);
      strings.push_back(item.Scalar());
    }
    const Scalar first = kinds.front();
    bool numeric = true, same = true;
    for (Scalar k : kinds) {
      same = same && k == first;
      numeric = numeric && (k == Scalar::kInteger || k == Scalar::kDouble);
    }
    if (same && first == Scalar::kBool) {return ParameterValue(bools);}
    if (same && first == Scalar::kInteger) {return ParameterValue(ints);}
    if (numeric) {return ParameterValue(doubles);}
    if (same && first == Scalar::kString) {return ParameterValue(strings);}
    throw ParameterFileError(at + ": array mixes types (all elements must be bool, integer, "
            "double or string)");
  }
  throw ParameterFileError(at + ": unsupported value");
}

void flatten(const YAML::Node & map, const std::string & prefix, const std::string & origin,
  std::vector<Parameter> & out)
{
  for (const auto & kv : map) {
    const std::string key = prefix + kv.first.as<std::string>();
    if (kv.second.IsMap()) {
      flatten(kv.second, key + ".", origin, out);
      continue;
    }
    ParameterValue value = to_value(kv.second, origin, key);
    bool replaced = false;
    for (Parameter & p : out) {
      if (p.name == key) {
        p.value = value;
        replaced = true;
      }
    }
    if (!replaced) {out.push_back(Parameter{key, std::move(value)});}
  }
}

}  // namespace

bool node_pattern_matches(const std::string & pattern, const std::string & node_fqn)
{
  return glob_tokens(split(pattern), 0, split(node_fqn), 0);
}

std::vector<Parameter> parse_parameter_yaml(
  const std::string & yaml_text, const std::string & node_fqn, const std::string & origin)
{
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception & e) {
    throw ParameterFileError(origin + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " +
            e.msg);
  }
  if (root.IsNull()) {return {};}
  if (!root.IsMap()) {
    throw ParameterFileError(origin + ": expected a mapping of node names to "
            "{ros__parameters: ...} at the top level");
  }
  std::vector<Parameter> out;
  for (const auto & section : root) {
    const std::string pattern = section.first.as<std::string>();
    if (!section.second.IsMap() || !section.second["ros__parameters"]) {
      throw ParameterFileError(where(origin, section.first) + ": node entry '" + pattern +
              "' must contain 'ros__parameters'");
    }
    const YAML::Node params = section.second["ros__parameters"];
    if (!params.IsMap() && !params.IsNull()) {
      throw ParameterFileError(where(origin, params) + ": 'ros__parameters' of '" + pattern +
              "' must be a mapping");
    }
    for (const auto & kv : section.second) {
      if (kv.first.as<std::string>() != "ros__parameters") {
        throw ParameterFileError(where(origin, kv.first) + ": unexpected key '" +
                kv.first.as<std::string>() + "' in node entry '" + pattern +
                "' (expected only ros__parameters)");
      }
    }
    if (params.IsNull() || !node_pattern_matches(pattern, node_fqn)) {
      // Still validate the values so a typo is reported whichever node loads the file.
      std::vector<Parameter> ignored;
      if (params.IsMap()) {flatten(params, "", origin, ignored);}
      continue;
    }
    flatten(params, "", origin, out);
  }
  return out;
}

std::vector<Parameter> load_parameter_file(const std::string & path, const std::string & node_fqn)
{
  std::ifstream f(path);
  if (!f) {
    throw ParameterFileError(path + ": cannot open parameter file");
  }
  std::stringstream ss;
  ss << f.rdbuf();
  return parse_parameter_yaml(ss.str(), node_fqn, path);
}

ParameterValue parse_parameter_value(const std::string & text)
{
  YAML::Node node;
  try {
    node = YAML::Load(text);
  } catch (const YAML::Exception & e) {
    throw ParameterFileError("invalid parameter value '" + text + "': " + e.msg);
  }
  if (node.IsNull()) {return ParameterValue(std::string());}
  return to_value(node, "command line", text);
}

}  // namespace mantis
