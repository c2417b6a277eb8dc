#include "mantis_runtime/names.hpp"

#include <stdexcept>

#include "mantis_rmw/middleware.hpp"

namespace mantis {
namespace {

bool is_token_char(char c) {
  return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
}
bool is_digit(char c) { return c >= '0' && c <= '9'; }

[[noreturn]] void fail(std::string_view what, const std::string& name, const std::string& why) {
  throw std::invalid_argument("invalid " + std::string(what) + " name '" + name + "': " + why);
}

// Checks "/tok/tok..." tokens; `what` for errors.
void check_tokens(const std::string& name, std::string_view what, std::size_t start) {
  std::size_t token_start = start;
  for (std::size_t i = start; i <= name.size(); ++i) {
    if (i == name.size() || name[i] == '/') {
      if (i == token_start) {
        fail(what, name, i == name.size() ? "must not end with '/'" : "must not contain '//'");
      }
      if (is_digit(name[token_start])) {
        fail(what, name, "token '" + name.substr(token_start, i - token_start) +
                             "' must not start with a digit");
      }
      token_start = i + 1;
      continue;
    }
    if (!is_token_char(name[i])) {
      fail(what, name, std::string("character '") + name[i] +
                           "' is not allowed (only letters, digits, '_' and '/')");
    }
  }
}

}  // namespace

void validate_node_name(const std::string& name) {
  if (name.empty()) fail("node", name, "must not be empty");
  if (name.size() > 255) fail("node", name, "longer than 255 characters");
  if (is_digit(name[0])) fail("node", name, "must not start with a digit");
  for (char c : name) {
    if (!is_token_char(c)) {
      fail("node", name, std::string("character '") + c +
                             "' is not allowed (only letters, digits and '_')");
    }
  }
}

void validate_namespace(const std::string& ns) {
  if (ns.empty()) fail("namespace", ns, "must not be empty (use \"/\")");
  if (ns[0] != '/') fail("namespace", ns, "must start with '/'");
  if (ns == "/") return;
  check_tokens(ns, "namespace", 1);
}

void validate_fully_qualified_name(const std::string& name, std::string_view what) {
  if (name.empty()) fail(what, name, "must not be empty");
  if (name[0] != '/') fail(what, name, "must be absolute (start with '/')");
  if (name == "/") fail(what, name, "must not be only '/'");
  check_tokens(name, what, 1);
}

void validate_topic_name(const std::string& name, std::string_view what) {
  if (name.empty()) fail(what, name, "must not be empty");
  if (name.find('~', 1) != std::string::npos) fail(what, name, "'~' is only allowed at the start");
  if (name[0] == '~' && name.size() > 1 && name[1] != '/') {
    fail(what, name, "'~' must be followed by '/'");
  }
  int depth = 0;
  for (char c : name) {
    if (c == '{') {
      if (++depth > 1) fail(what, name, "nested '{'");
    } else if (c == '}') {
      if (--depth < 0) fail(what, name, "unbalanced '}'");
    } else if (!is_token_char(c) && c != '/' && c != '~') {
      fail(what, name, std::string("character '") + c + "' is not allowed");
    }
  }
  if (depth != 0) fail(what, name, "unbalanced '{'");
  if (name.size() > 1 && name.back() == '/') fail(what, name, "must not end with '/'");
  if (name.find("//") != std::string::npos) fail(what, name, "must not contain '//'");
  if (name[0] != '/' && name[0] != '~' && name[0] != '{' && is_digit(name[0])) {
    fail(what, name, "must not start with a digit");
  }
}

std::string fully_qualified_node_name(const std::string& ns, const std::string& name) {
  return ns == "/" ? "/" + name : ns + "/" + name;
}

std::string expand_topic_name(const std::string& name, const std::string& node_name,
                              const std::string& node_namespace, std::string_view what) {
  validate_topic_name(name, what);
  const std::string fqn = fully_qualified_node_name(node_namespace, node_name);
  std::string s;
  if (name == "~") {
    s = fqn;
  } else if (name.rfind("~/", 0) == 0) {
    s = fqn + name.substr(1);
  } else {
    s = name;
  }
  // substitutions
  std::string out;
  for (std::size_t i = 0; i < s.size(); ++i) {
    if (s[i] != '{') {
      out += s[i];
      continue;
    }
    const std::size_t close = s.find('}', i);
    const std::string key = s.substr(i + 1, close - i - 1);
    if (key == "node") {
      out += node_name;
    } else if (key == "ns" || key == "namespace") {
      out += node_namespace == "/" ? "" : node_namespace;
    } else {
      fail(what, name, "unknown substitution '{" + key + "}' (known: {node}, {ns}, {namespace})");
    }
    i = close;
  }
  if (out.empty() || out[0] != '/') {
    out = node_namespace == "/" ? "/" + out : node_namespace + "/" + out;
  }
  validate_fully_qualified_name(out, what);
  return out;
}

RemapRule parse_remap_rule(const std::string& rule) {
  const std::size_t sep = rule.find(":=");
  if (sep == std::string::npos || sep == 0 || sep + 2 >= rule.size()) {
    throw std::invalid_argument("invalid remap rule '" + rule + "': expected 'from:=to'");
  }
  RemapRule r;
  std::string lhs = rule.substr(0, sep);
  r.to = rule.substr(sep + 2);
  const std::size_t colon = lhs.find(':');
  if (colon != std::string::npos) {
    r.node = lhs.substr(0, colon);
    lhs = lhs.substr(colon + 1);
    validate_node_name(r.node);
  }
  if (lhs == "__ns") {
    r.kind = RemapRule::Kind::node_namespace;
    std::string ns = r.to;
    if (ns[0] != '/') ns = "/" + ns;
    if (ns.size() > 1 && ns.back() == '/') ns.pop_back();
    validate_namespace(ns);
    r.to = ns;
  } else if (lhs == "__node" || lhs == "__name") {
    r.kind = RemapRule::Kind::node_name;
    validate_node_name(r.to);
  } else {
    r.kind = RemapRule::Kind::name;
    validate_topic_name(lhs, "remap source");
    validate_topic_name(r.to, "remap target");
  }
  r.from = lhs;
  return r;
}

RosArguments parse_ros_arguments(const std::vector<std::string>& args) {
  RosArguments out;
  bool in_ros = false;
  for (std::size_t i = 0; i < args.size(); ++i) {
    const std::string& a = args[i];
    if (!in_ros) {
      if (a == "--ros-args") {
        in_ros = true;
      } else {
        out.unparsed.push_back(a);
      }
      continue;
    }
    if (a == "--") {
      in_ros = false;
      continue;
    }
    if (a == "--ros-args") continue;
    auto value = [&](const char* flag) -> std::string {
      if (i + 1 >= args.size()) {
        throw std::invalid_argument(std::string("--ros-args: ") + flag + " needs a value");
      }
      return args[++i];
    };
    if (a == "-r" || a == "--remap") {
      out.remaps.push_back(parse_remap_rule(value("-r")));
    } else if (a == "-p" || a == "--param") {
      const std::string p = value("-p");
      const std::size_t sep = p.find(":=");
      if (sep == std::string::npos || sep == 0) {
        throw std::invalid_argument("--ros-args -p '" + p + "': expected 'name:=value'");
      }
      out.parameters.emplace_back(p.substr(0, sep), p.substr(sep + 2));
    } else if (a == "--params-file") {
      out.params_files.push_back(value("--params-file"));
    } else if (a == "--log-level") {
      out.log_level = value("--log-level");
    } else if (a == "-e" || a == "--enclave") {
      const std::string enclave = value("--enclave");
      try {
        validate_namespace(enclave);  // rcl's rule: an absolute name like a namespace
      } catch (const std::invalid_argument& e) {
        throw std::invalid_argument("--ros-args --enclave '" + enclave + "': " + e.what());
      }
      out.enclave = enclave;
    } else if (a == "--disable-rosout-logs" || a == "--enable-rosout-logs" ||
               a == "--disable-stdout-logs" || a == "--enable-stdout-logs" ||
               a == "--disable-external-lib-logs" || a == "--enable-external-lib-logs") {
      // logging switches accepted for compatibility
    } else {
      throw std::invalid_argument("--ros-args: unknown argument '" + a + "'");
    }
  }
  return out;
}

std::string apply_remaps(const std::string& expanded_name, const std::vector<RemapRule>& rules,
                         const std::string& node_name, const std::string& node_namespace) {
  for (const RemapRule& r : rules) {
    if (r.kind != RemapRule::Kind::name) continue;
    if (!r.node.empty() && r.node != node_name) continue;
    if (expand_topic_name(r.from, node_name, node_namespace, "remap source") == expanded_name) {
      return expand_topic_name(r.to, node_name, node_namespace, "remap target");
    }
  }
  return expanded_name;
}

namespace {
std::string checked_dds(std::string s, const std::string& ros) {
  if (s.size() > rmw::kMaxTopicNameLength) {
    throw std::invalid_argument("name '" + ros + "' gives DDS topic '" + s + "' longer than " +
                                std::to_string(rmw::kMaxTopicNameLength) + " characters");
  }
  return s;
}
}  // namespace

std::string to_dds_topic(const std::string& fq) { return checked_dds("rt" + fq, fq); }
std::string to_dds_request_topic(const std::string& fq) {
  return checked_dds("rq" + fq + "Request", fq);
}
std::string to_dds_reply_topic(const std::string& fq) { return checked_dds("rr" + fq + "Reply", fq); }

std::string dds_type_to_ros(const std::string& dds) {
  // pkg::msg::dds_::Name_  (also srv)
  const std::size_t a = dds.find("::");
  if (a == std::string::npos) return {};
  const std::size_t b = dds.find("::", a + 2);
  if (b == std::string::npos) return {};
  const std::string mid = dds.substr(a + 2, b - a - 2);
  const std::string rest = dds.substr(b + 2);
  if (rest.rfind("dds_::", 0) != 0 || rest.size() < 8 || rest.back() != '_') return {};
  return dds.substr(0, a) + "/" + mid + "/" + rest.substr(6, rest.size() - 7);
}

std::string ros_type_to_dds(const std::string& ros) {
  const std::size_t a = ros.find('/');
  const std::size_t b = ros.find('/', a + 1);
  if (a == std::string::npos || b == std::string::npos) {
    throw std::invalid_argument("type name '" + ros + "' is not of the form pkg/msg/Name");
  }
  return ros.substr(0, a) + "::" + ros.substr(a + 1, b - a - 1) + "::dds_::" + ros.substr(b + 1) +
         "_";
}

}  // namespace mantis
