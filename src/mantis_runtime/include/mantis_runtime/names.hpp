// ROS 2 names: validation, expansion of relative and private names,
// remapping rules and the ROS <-> DDS name mapping.
#pragma once

#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace mantis {

/// Throws std::invalid_argument naming `name` and the broken rule unless it is
/// a valid ROS node name: [A-Za-z0-9_]+, not starting with a digit, at most 255
/// characters.
void validate_node_name(const std::string& name);
/// Valid namespace: "/" or "/tok/tok" with tokens as node names.
void validate_namespace(const std::string& ns);
/// A topic or service name as a user writes it (relative, "~/..." private,
/// absolute; "{node}" / "{ns}" substitutions allowed). `what` names it in errors
/// ("topic", "service").
void validate_topic_name(const std::string& name, std::string_view what = "topic");
/// A fully qualified name: absolute, tokens [A-Za-z0-9_] not starting with a digit,
/// no "//", no trailing "/".
void validate_fully_qualified_name(const std::string& name, std::string_view what = "topic");

/// Expands `name` for a node: "~" -> node FQN, "~/x" -> FQN + "/x", "x" -> ns + "/x",
/// "{node}", "{ns}", "{namespace}" substituted. The result is validated.
std::string expand_topic_name(const std::string& name, const std::string& node_name,
                              const std::string& node_namespace, std::string_view what = "topic");

/// "/ns" + "/" + "name" (ns "/" gives "/name").
std::string fully_qualified_node_name(const std::string& ns, const std::string& name);

/// One "-r" rule: `[node:]from:=to`, or the special `__ns:=`, `__node:=` (`__name:=`).
struct RemapRule {
  std::string node;   ///< empty: applies to every node
  std::string from;   ///< as written (may be relative)
  std::string to;
  enum class Kind { name, node_name, node_namespace } kind = Kind::name;
};

/// Parses "from:=to" / "node:from:=to" / "__ns:=/x" / "__node:=n". Throws
/// std::invalid_argument naming the rule.
RemapRule parse_remap_rule(const std::string& rule);

/// What `--ros-args ... [--]` carries.
struct RosArguments {
  std::vector<RemapRule> remaps;
  /// `-p name:=value` in order; values are YAML scalars/lists as text.
  std::vector<std::pair<std::string, std::string>> parameters;
  /// `--params-file FILE` in order.
  std::vector<std::string> params_files;
  std::optional<std::string> log_level;
  /// `--enclave /e` (or `-e`): the DDS Security enclave of the process's
  /// participant (keystore directory enclaves/e; ROS_SECURITY_ENCLAVE_OVERRIDE
  /// still takes precedence). Absolute, as a namespace.
  std::optional<std::string> enclave;
  /// Arguments not inside --ros-args (argv[0] included when given).
  std::vector<std::string> unparsed;
};

/// Parses a full argument vector. Throws std::invalid_argument naming the
/// flag for a missing or malformed value and for unknown --ros-args flags.
RosArguments parse_ros_arguments(const std::vector<std::string>& args);

/// Applies the first rule of `rules` that matches the expanded `name` for this
/// node (node-specific rules only for `node_name`). Returns the name unchanged
/// when none matches.
std::string apply_remaps(const std::string& expanded_name, const std::vector<RemapRule>& rules,
                         const std::string& node_name, const std::string& node_namespace);

/// ROS <-> DDS names.
inline constexpr std::string_view kTopicPrefix = "rt";
inline constexpr std::string_view kRequestPrefix = "rq";
inline constexpr std::string_view kReplyPrefix = "rr";
/// "/a/b" -> "rt/a/b" (throws std::invalid_argument when longer than 256).
std::string to_dds_topic(const std::string& fq_topic);
/// "/srv" -> "rq/srvRequest" / "rr/srvReply".
std::string to_dds_request_topic(const std::string& fq_service);
std::string to_dds_reply_topic(const std::string& fq_service);
/// "pkg::msg::dds_::Name_" -> "pkg/msg/Name"; empty when it is not of that form.
std::string dds_type_to_ros(const std::string& dds_type);
/// "pkg/msg/Name" -> "pkg::msg::dds_::Name_".
std::string ros_type_to_dds(const std::string& ros_type);

}  // namespace mantis
