// Reading, validating and writing world YAML files (format: WORLD_FORMAT.md).
#pragma once

#include <stdexcept>
#include <string>

#include "mantis_sim/world.hpp"

namespace mantis_sim
{

/// Thrown for a malformed or inconsistent world. The message names the source
/// (file), the key path (e.g. `doors[2].width`), the line and the expectation.
class WorldFormatError : public std::invalid_argument
{
public:
  using std::invalid_argument::invalid_argument;
};

/// Parse a world from YAML text. `source_name` is used in error messages.
World parse_world(const std::string& yaml_text, const std::string& source_name = "<string>");

/// Read a world file; throws WorldFormatError (bad content) or std::runtime_error (unreadable).
World load_world(const std::string& path);

/// Cross-reference and range checks (ids unique, references resolve, doorways fit
/// their walls, objects inside rooms...). parse_world calls it; call it on worlds
/// built in code. Throws WorldFormatError naming `source_name` and the key.
void validate_world(const World& world, const std::string& source_name = "<world>");

/// Deterministic YAML text of a world: same world => same bytes; numbers are
/// written in shortest round-trip form so parse_world(world_to_yaml(w)) == w.
std::string world_to_yaml(const World& world);

/// Write world_to_yaml(world) to `path` (throws std::runtime_error when it cannot).
void save_world(const World& world, const std::string& path);

}  // namespace mantis_sim
