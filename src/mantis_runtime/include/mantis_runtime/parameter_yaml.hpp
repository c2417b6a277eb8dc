// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_RUNTIME__PARAMETER_YAML_HPP_
#define MANTIS_RUNTIME__PARAMETER_YAML_HPP_

/// @file
/// ROS 2 parameter files:
///
///     /**:                      # every node
///       ros__parameters:
///         use_sim_time: true
///     /scanner/driver:          # one node by fully qualified name (also "scanner/driver")
///       ros__parameters:
///         exposure: 0.01
///         stage: {axis: [0.0, 1.0, 0.0]}   # nested maps flatten to "stage.axis"
///
/// Keys select nodes by fully qualified name; `*` matches one name token and `**` any number
/// of tokens (so `/**/driver` matches every node called driver). A plain name (`driver`)
/// means `/driver`. Every matching section applies, in file order, later ones winning.

#include <stdexcept>
#include <string>
#include <vector>

#include "mantis_runtime/parameter_value.hpp"

namespace mantis
{

/// A malformed parameter file or value; the message names the file, line and key.
class ParameterFileError : public std::runtime_error
{
public:
  using std::runtime_error::runtime_error;
};

/// The parameters a parameter file gives to the node with fully qualified name `node_fqn`.
/// Throws ParameterFileError for an unreadable file, bad YAML, a section without
/// `ros__parameters`, or values whose type cannot be a parameter (mixed arrays, nulls,
/// empty arrays).
std::vector<Parameter> load_parameter_file(const std::string & path, const std::string & node_fqn);

/// Same, from YAML text (`origin` names it in error messages).
std::vector<Parameter> parse_parameter_yaml(
  const std::string & yaml_text, const std::string & node_fqn, const std::string & origin);

/// The value of a command-line override (`-p name:=VALUE`), typed as YAML reads it:
/// "true" → bool, "3" → integer, "2.5" → double, "[1, 2]" → integer array, "'3'" → string.
ParameterValue parse_parameter_value(const std::string & text);

/// True when a parameter-file key (e.g. "/**", "/ns/*", "driver") selects `node_fqn`.
bool node_pattern_matches(const std::string & pattern, const std::string & node_fqn);

}  // namespace mantis

#endif  // MANTIS_RUNTIME__PARAMETER_YAML_HPP_
