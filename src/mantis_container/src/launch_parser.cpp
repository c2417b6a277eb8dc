// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_container/launch_parser.hpp"

#include <sys/stat.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

namespace mantis::launch
{
namespace fs = std::filesystem;

std::vector<std::string> ProcessDescription::arguments() const
{
  std::vector<std::string> a = extra_args;
  a.push_back("--ros-args");
  if (!name.empty()) {a.insert(a.end(), {"-r", "__node:=" + name});}
  if (!namespace_.empty()) {a.insert(a.end(), {"-r", "__ns:=" + namespace_});}
  for (const ParamEntry & p : params) {
    if (!p.file.empty()) {
      a.insert(a.end(), {"--params-file", p.file});
    } else {
      a.insert(a.end(), {"-p", p.name + ":=" + p.value});
    }
  }
  for (const Remap & r : remaps) {a.insert(a.end(), {"-r", r.from + ":=" + r.to});}
  return a;
}

std::vector<std::string> default_prefixes()
{
  std::vector<std::string> out;
  std::set<std::string> seen;
  for (const char * var : {"MANTIS_PREFIX_PATH", "AMENT_PREFIX_PATH", "CMAKE_PREFIX_PATH"}) {
    const char * v = std::getenv(var);
    if (v == nullptr) {continue;}
    std::stringstream ss(v);
    std::string p;
    while (std::getline(ss, p, ':')) {
      if (!p.empty() && seen.insert(p).second) {out.push_back(p);}
    }
  }
  return out;
}

std::string find_package_share(const std::string & package, const std::vector<std::string> & prefixes)
{
  for (const std::string & prefix : prefixes) {
    const fs::path share = fs::path(prefix) / "share" / package;
    std::error_code ec;
    if (fs::is_directory(share, ec)) {return share.string();}
  }
  return {};
}

std::map<std::string, std::string> component_index(const std::string & package,
  const std::vector<std::string> & prefixes)
{
  std::map<std::string, std::string> out;
  for (const std::string & prefix : prefixes) {
    const fs::path index = fs::path(prefix) / "share/ament_index/resource_index/mantis_components" /
      package;
    std::ifstream f(index);
    std::string line;
    while (std::getline(f, line)) {
      const auto semi = line.find(';');
      if (semi == std::string::npos) {continue;}
      fs::path lib = line.substr(semi + 1);
      if (lib.is_relative()) {lib = fs::path(prefix) / lib;}
      out.emplace(line.substr(0, semi), lib.string());
    }
    if (!out.empty()) {break;}
  }
  return out;
}

namespace
{

bool is_executable_file(const fs::path & p)
{
  std::error_code ec;
  return fs::is_regular_file(p, ec) && ::access(p.c_str(), X_OK) == 0;
}

struct Scope
{
  std::map<std::string, std::string> vars;
  std::string ns;   // pushed namespace, fully qualified or ''
};

std::string join_ns(const std::string & base, const std::string & rel)
{
  if (rel.empty()) {return base;}
  if (rel.front() == '/') {return rel == "/" ? std::string() : rel;}
  return base + "/" + rel;
}

class Parser
{
public:
  explicit Parser(const ParseOptions & options) : options_(options) {}

  LaunchDescription parse(const std::string & path)
  {
    Scope scope;
    parse_file(path, scope, options_.args, 0, true);
    return std::move(out_);
  }

private:
  [[noreturn]] void fail(const YAML::Node & node, const std::string & what) const
  {
    const int line = node.IsDefined() ? node.Mark().line + 1 : 0;
    throw LaunchError(file_ + ":" + std::to_string(line > 0 ? line : 1) + ": " + what);
  }

  std::string where(const YAML::Node & node) const
  {
    return file_ + ":" + std::to_string(node.Mark().line + 1);
  }

  void check_keys(const YAML::Node & node, const std::string & entry,
    const std::set<std::string> & allowed, const std::set<std::string> & required) const
  {
    if (!node.IsMap()) {fail(node, "'" + entry + "' expects a mapping of attributes");}
    for (const auto & kv : node) {
      const std::string key = kv.first.as<std::string>();
      if (!allowed.count(key)) {
        std::string list;
        for (const auto & a : allowed) {list += (list.empty() ? "" : ", ") + a;}
        fail(kv.first, "unknown attribute '" + key + "' in '" + entry + "' (expected one of: " +
          list + ")");
      }
    }
    for (const std::string & r : required) {
      if (!node[r]) {fail(node, "'" + entry + "' is missing the required attribute '" + r + "'");}
    }
  }

  std::string subst(const std::string & text, const Scope & scope, const YAML::Node & at) const
  {
    std::string out;
    std::size_t i = 0;
    while (i < text.size()) {
      if (text.compare(i, 2, "$(") != 0) {
        out += text[i++];
        continue;
      }
      // Find the matching ')' (substitutions may nest).
      int depth = 0;
      std::size_t j = i;
      for (; j < text.size(); ++j) {
        if (text.compare(j, 2, "$(") == 0) {++depth; ++j; continue;}
        if (text[j] == ')' && --depth == 0) {break;}
      }
      if (j >= text.size()) {fail(at, "unterminated substitution in '" + text + "'");}
      const std::string inner = subst(text.substr(i + 2, j - i - 2), scope, at);
      std::istringstream words(inner);
      std::string kind;
      words >> kind;
      std::vector<std::string> w;
      for (std::string s; words >> s;) {w.push_back(s);}
      if (kind == "arg" || kind == "var") {
        if (w.size() != 1) {fail(at, "$(" + kind + " NAME) takes one name");}
        auto it = scope.vars.find(w[0]);
        if (it == scope.vars.end()) {
          fail(at, "$(" + kind + " " + w[0] + "): no argument or variable '" + w[0] +
            "' is declared before this point");
        }
        out += it->second;
      } else if (kind == "env") {
        if (w.empty() || w.size() > 2) {fail(at, "$(env NAME [DEFAULT]) takes one or two words");}
        const char * v = std::getenv(w[0].c_str());
        if (v != nullptr) {
          out += v;
        } else if (w.size() == 2) {
          out += w[1] == "''" || w[1] == "\"\"" ? std::string() : w[1];
        } else {
          fail(at, "$(env " + w[0] + "): environment variable not set and no default given");
        }
      } else if (kind == "find-pkg-share") {
        if (w.size() != 1) {fail(at, "$(find-pkg-share PKG) takes one package name");}
        const std::string share = find_package_share(w[0], options_.prefixes);
        if (share.empty()) {
          fail(at, "$(find-pkg-share " + w[0] + "): package '" + w[0] +
            "' not found (source install/setup.bash?)");
        }
        out += share;
      } else if (kind == "dirname") {
        out += fs::path(file_).parent_path().string();
      } else if (kind == "equals" || kind == "not-equals") {
        // As ROS 2 launch: "true" or "false", for if/unless. An empty operand is written ''.
        if (w.size() != 2) {fail(at, "$(" + kind + " A B) takes two words (write an empty one as '')");}
        auto word = [](const std::string & v) {return v == "''" || v == "\"\"" ? std::string() : v;};
        const bool same = word(w[0]) == word(w[1]);
        out += (kind == "equals") == same ? "true" : "false";
      } else {
        fail(at, "unknown substitution '$(" + kind + " ...)' (known: arg, var, env, "
          "find-pkg-share, dirname, equals, not-equals)");
      }
      i = j + 1;
    }
    return out;
  }

  std::string scalar(const YAML::Node & node, const Scope & scope, const std::string & what) const
  {
    if (!node.IsScalar()) {fail(node, "'" + what + "' must be a single value");}
    return subst(node.Scalar(), scope, node);
  }

  bool boolean(const YAML::Node & node, const Scope & scope, const std::string & what) const
  {
    const std::string v = scalar(node, scope, what);
    if (v == "true" || v == "True" || v == "1") {return true;}
    if (v == "false" || v == "False" || v == "0") {return false;}
    fail(node, "'" + what + "' must be true or false, got '" + v + "'");
  }

  // The entry's `if:` / `unless:` condition (ROS 2 launch attributes): true, false, 1 or 0 after
  // substitution. An entry whose condition does not hold is skipped whole.
  bool condition_holds(const YAML::Node & body, const Scope & scope) const
  {
    if (!body.IsMap()) {return true;}
    if (body["if"] && body["unless"]) {fail(body, "an entry takes 'if' or 'unless', not both");}
    if (body["if"]) {return boolean(body["if"], scope, "if");}
    if (body["unless"]) {return !boolean(body["unless"], scope, "unless");}
    return true;
  }

  // YAML value text for -p name:=value (lists and maps in flow style, substitutions applied).
  std::string value_text(const YAML::Node & node, const Scope & scope) const
  {
    if (node.IsScalar()) {return subst(node.Scalar(), scope, node);}
    YAML::Emitter e;
    e << YAML::Flow << node;
    return subst(e.c_str(), scope, node);
  }

  std::vector<ParamEntry> params(const YAML::Node & list, const Scope & scope) const
  {
    std::vector<ParamEntry> out;
    if (!list.IsSequence()) {fail(list, "'param' expects a list of {name, value} or {from}");}
    for (const YAML::Node & p : list) {
      check_keys(p, "param", {"name", "value", "from"}, {});
      ParamEntry e;
      if (p["from"]) {
        e.file = scalar(p["from"], scope, "from");
        std::error_code ec;
        if (!fs::is_regular_file(e.file, ec)) {
          fail(p["from"], "parameter file '" + e.file + "' does not exist");
        }
      } else {
        if (!p["name"] || !p["value"]) {fail(p, "'param' needs 'name' and 'value', or 'from'");}
        e.name = scalar(p["name"], scope, "name");
        e.value = value_text(p["value"], scope);
      }
      out.push_back(std::move(e));
    }
    return out;
  }

  std::vector<Remap> remaps(const YAML::Node & list, const Scope & scope) const
  {
    std::vector<Remap> out;
    if (!list.IsSequence()) {fail(list, "'remap' expects a list of {from, to}");}
    for (const YAML::Node & r : list) {
      check_keys(r, "remap", {"from", "to"}, {"from", "to"});
      out.push_back({scalar(r["from"], scope, "from"), scalar(r["to"], scope, "to")});
    }
    return out;
  }

  std::string resolve_executable(const std::string & pkg, const std::string & exec,
    const YAML::Node & at) const
  {
    if (!options_.resolve) {return exec;}
    if (find_package_share(pkg, options_.prefixes).empty()) {
      fail(at, "package '" + pkg + "' not found in any prefix (source install/setup.bash?)");
    }
    std::string searched;
    for (const std::string & prefix : options_.prefixes) {
      for (const fs::path & p : {fs::path(prefix) / "lib" / pkg / exec, fs::path(prefix) / "bin" / exec}) {
        if (is_executable_file(p)) {return p.string();}
        searched += (searched.empty() ? "" : ", ") + p.string();
      }
    }
    fail(at, "executable '" + exec + "' not found in package '" + pkg + "' (searched: " +
      searched + ")");
  }

  ProcessDescription process(const YAML::Node & n, const Scope & scope, bool container)
  {
    const std::string entry = container ? "node_container" : "node";
    std::set<std::string> allowed{"pkg", "exec", "name", "namespace", "param", "remap", "respawn",
      "respawn_delay", "output", "args", "on_exit", "if", "unless"};
    if (container) {allowed.insert("composable_node");}
    check_keys(n, entry, allowed, container ? std::set<std::string>{"pkg", "exec", "name"} :
      std::set<std::string>{"pkg", "exec"});
    ProcessDescription p;
    p.origin = where(n);
    p.is_container = container;
    p.package = scalar(n["pkg"], scope, "pkg");
    p.executable = scalar(n["exec"], scope, "exec");
    p.path = resolve_executable(p.package, p.executable, n["exec"]);
    if (n["name"]) {p.name = scalar(n["name"], scope, "name");}
    p.namespace_ = join_ns(scope.ns, n["namespace"] ? scalar(n["namespace"], scope, "namespace") : "");
    if (n["param"]) {p.params = params(n["param"], scope);}
    if (n["remap"]) {p.remaps = remaps(n["remap"], scope);}
    if (n["respawn"]) {p.respawn = boolean(n["respawn"], scope, "respawn");}
    if (n["respawn_delay"]) {
      try {
        p.respawn_delay = std::stod(scalar(n["respawn_delay"], scope, "respawn_delay"));
      } catch (const std::exception &) {
        fail(n["respawn_delay"], "'respawn_delay' must be a number of seconds");
      }
    }
    if (n["output"]) {
      p.output = scalar(n["output"], scope, "output");
      if (p.output != "screen" && p.output != "log" && p.output != "both") {
        fail(n["output"], "'output' must be screen, log or both, got '" + p.output + "'");
      }
    }
    if (n["on_exit"]) {
      const std::string action = scalar(n["on_exit"], scope, "on_exit");
      if (action != "shutdown") {
        fail(n["on_exit"], "'on_exit' supports only 'shutdown', got '" + action + "'");
      }
      p.shutdown_on_exit = true;
    }
    if (n["args"]) {
      std::istringstream ss(scalar(n["args"], scope, "args"));
      for (std::string a; ss >> a;) {p.extra_args.push_back(a);}
    }
    if (container && n["composable_node"]) {
      const YAML::Node list = n["composable_node"];
      if (!list.IsSequence()) {fail(list, "'composable_node' expects a list");}
      for (const YAML::Node & c : list) {p.components.push_back(component(c, scope));}
    }
    return p;
  }

  ComposableNode component(const YAML::Node & c, const Scope & scope) const
  {
    check_keys(c, "composable_node", {"pkg", "plugin", "name", "namespace", "param", "remap",
      "extra_arg"}, {"pkg", "plugin"});
    ComposableNode out;
    out.origin = where(c);
    out.package = scalar(c["pkg"], scope, "pkg");
    out.plugin = scalar(c["plugin"], scope, "plugin");
    if (options_.resolve) {
      const auto index = component_index(out.package, options_.prefixes);
      auto it = index.find(out.plugin);
      if (it == index.end()) {
        std::string known;
        for (const auto & [cls, lib] : index) {known += (known.empty() ? "" : ", ") + cls;}
        fail(c["plugin"], "plugin '" + out.plugin + "' is not registered by package '" +
          out.package + "' (" + (known.empty() ? "it registers no components" :
          "it registers: " + known) + ")");
      }
      out.library = it->second;
    }
    if (c["name"]) {out.name = scalar(c["name"], scope, "name");}
    out.namespace_ = join_ns(scope.ns, c["namespace"] ? scalar(c["namespace"], scope, "namespace") : "");
    if (c["param"]) {out.params = params(c["param"], scope);}
    if (c["remap"]) {out.remaps = remaps(c["remap"], scope);}
    if (c["extra_arg"]) {
      const YAML::Node list = c["extra_arg"];
      if (!list.IsSequence()) {fail(list, "'extra_arg' expects a list of {name, value}");}
      for (const YAML::Node & e : list) {
        check_keys(e, "extra_arg", {"name", "value"}, {"name", "value"});
        out.extra_args[scalar(e["name"], scope, "name")] = scalar(e["value"], scope, "value");
      }
    }
    return out;
  }

  void parse_list(const YAML::Node & list, Scope & scope, int depth)
  {
    if (!list.IsSequence()) {fail(list, "expected a list of launch entries");}
    for (const YAML::Node & item : list) {
      if (!item.IsMap() || item.size() != 1) {
        fail(item, "each launch entry is a mapping with one key (arg, let, include, group, "
          "push-ros-namespace, node, node_container)");
      }
      const std::string kind = item.begin()->first.as<std::string>();
      const YAML::Node body = item.begin()->second;
      const bool conditional = kind == "group" || kind == "include" || kind == "node" ||
        kind == "node_container" || kind == "load_composable_node";
      if (conditional && !condition_holds(body, scope)) {continue;}
      if (kind == "arg") {
        check_keys(body, "arg", {"name", "default", "description", "choices"}, {"name"});
        const std::string name = scalar(body["name"], scope, "name");
        declared_.insert(name);
        auto given = given_.find(name);
        if (given != given_.end()) {
          scope.vars[name] = given->second;
        } else if (body["default"]) {
          scope.vars[name] = scalar(body["default"], scope, "default");
        } else {
          fail(body, "launch argument '" + name + "' has no default and was not given (pass " +
            name + ":=VALUE)");
        }
        if (body["choices"]) {
          if (!body["choices"].IsSequence()) {fail(body["choices"], "'choices' expects a list");}
          std::string choices;
          bool allowed = false;
          for (const YAML::Node & c : body["choices"]) {
            const std::string choice = scalar(c, scope, "choices");
            allowed = allowed || choice == scope.vars[name];
            choices += (choices.empty() ? "" : ", ") + choice;
          }
          if (!allowed) {
            fail(body, "launch argument '" + name + "' is '" + scope.vars[name] + "'; expected one of: " +
              choices);
          }
        }
        if (depth == 0) {out_.args[name] = scope.vars[name];}
      } else if (kind == "let") {
        check_keys(body, "let", {"name", "value"}, {"name", "value"});
        scope.vars[scalar(body["name"], scope, "name")] = scalar(body["value"], scope, "value");
      } else if (kind == "push-ros-namespace" || kind == "push_ros_namespace") {
        check_keys(body, kind, {"namespace"}, {"namespace"});
        scope.ns = join_ns(scope.ns, scalar(body["namespace"], scope, "namespace"));
      } else if (kind == "group") {
        check_keys(body, "group", {"scoped", "forwarding", "children", "if", "unless"}, {"children"});
        const bool scoped = !body["scoped"] || boolean(body["scoped"], scope, "scoped");
        if (scoped) {
          Scope inner = scope;
          parse_list(body["children"], inner, depth);
        } else {
          parse_list(body["children"], scope, depth);
        }
      } else if (kind == "include") {
        check_keys(body, "include", {"file", "arg", "if", "unless"}, {"file"});
        const std::string file = scalar(body["file"], scope, "file");
        std::map<std::string, std::string> args;
        if (body["arg"]) {
          if (!body["arg"].IsSequence()) {fail(body["arg"], "'arg' of include expects a list");}
          for (const YAML::Node & a : body["arg"]) {
            check_keys(a, "arg", {"name", "value"}, {"name", "value"});
            args[scalar(a["name"], scope, "name")] = scalar(a["value"], scope, "value");
          }
        }
        if (depth > 16) {fail(body, "includes nested deeper than 16 levels (a cycle?)");}
        std::error_code ec;
        if (!fs::is_regular_file(file, ec)) {fail(body["file"], "included file '" + file + "' does not exist");}
        Scope inner = scope;
        const std::string saved_file = file_;
        auto saved_given = given_;
        parse_file(file, inner, args, depth + 1, false);
        file_ = saved_file;
        given_ = saved_given;
      } else if (kind == "node") {
        out_.processes.push_back(process(body, scope, false));
      } else if (kind == "node_container") {
        out_.processes.push_back(process(body, scope, true));
      } else if (kind == "load_composable_node") {
        check_keys(body, "load_composable_node", {"target", "composable_node", "if", "unless"},
          {"target", "composable_node"});
        PendingLoad load;
        load.origin = where(body["target"]);
        load.target = join_ns(scope.ns, scalar(body["target"], scope, "target"));
        const YAML::Node nodes = body["composable_node"];
        if (!nodes.IsSequence()) {fail(nodes, "'composable_node' expects a list");}
        for (const YAML::Node & c : nodes) {load.components.push_back(component(c, scope));}
        pending_.push_back(std::move(load));
      } else {
        fail(item, "unknown launch entry '" + kind + "' (expected arg, let, include, group, "
          "push-ros-namespace, node, node_container or load_composable_node)");
      }
    }
  }

  void parse_file(const std::string & path, Scope & scope,
    const std::map<std::string, std::string> & given, int depth, bool top)
  {
    file_ = path;
    given_ = given;
    YAML::Node root;
    try {
      root = YAML::LoadFile(path);
    } catch (const YAML::BadFile &) {
      throw LaunchError(path + ": cannot read launch file");
    } catch (const YAML::Exception & e) {
      throw LaunchError(path + ":" + std::to_string(e.mark.line + 1) + ": invalid YAML: " + e.msg);
    }
    if (!root.IsMap() || !root["launch"] || root.size() != 1) {
      throw LaunchError(path + ":1: a launch file is a mapping with the single key 'launch'");
    }
    parse_list(root["launch"], scope, depth);
    if (top) {
      resolve_pending_loads();
      for (const auto & [name, value] : given) {
        if (!declared_.count(name)) {
          std::string list;
          for (const auto & d : declared_) {list += (list.empty() ? "" : ", ") + d;}
          throw LaunchError(path + ": unknown launch argument '" + name + "' (declared: " +
                  (list.empty() ? "none" : list) + ")");
        }
      }
    }
  }

  // load_composable_node: components for a container of this launch description, wherever
  // in the file (or its includes) that container is declared.
  struct PendingLoad
  {
    std::string target;   // fully qualified container node name
    std::string origin;   // FILE:LINE of the target attribute
    std::vector<ComposableNode> components;
  };

  static std::string fully_qualified(const ProcessDescription & p)
  {
    return (p.namespace_.empty() ? std::string() : p.namespace_) + "/" + p.name;
  }

  void resolve_pending_loads()
  {
    for (PendingLoad & load : pending_) {
      ProcessDescription * target = nullptr;
      std::string known;
      for (ProcessDescription & p : out_.processes) {
        if (!p.is_container) {continue;}
        known += (known.empty() ? "" : ", ") + fully_qualified(p);
        if (fully_qualified(p) == load.target) {target = &p;}
      }
      if (target == nullptr) {
        throw LaunchError(load.origin + ": load_composable_node target '" + load.target +
                "' is not a node_container of this launch (" +
                (known.empty() ? "it declares none" : "containers: " + known) +
                "); to load into a running container use 'mantis component load'");
      }
      for (ComposableNode & c : load.components) {target->components.push_back(std::move(c));}
    }
    pending_.clear();
  }

  ParseOptions options_;
  LaunchDescription out_;
  std::vector<PendingLoad> pending_;
  std::string file_;
  std::map<std::string, std::string> given_;
  std::set<std::string> declared_;
};

}  // namespace

LaunchDescription parse_launch_file(const std::string & path, const ParseOptions & options)
{
  return Parser(options).parse(path);
}

}  // namespace mantis::launch
