#pragma once
// Helpers shared by bag_reader.cpp parts (internal).

#include <filesystem>
#include <string>
#include <vector>

#include "mantis_bag/mcap_reader.hpp"
#include "mantis_bag/metadata.hpp"

namespace mantis_bag::detail
{

/// The .mcap files of a directory, ordered by the number after the last '_' (then by name).
std::vector<std::filesystem::path> list_mcap_files(const std::filesystem::path & dir);

/// Bag metadata computed from the files' summaries (topics from channels, QoS and type hash
/// from channel metadata, counts from statistics).
BagMetadata derive_metadata(
  const std::vector<const McapReader *> & readers, const std::vector<std::string> & rel_paths,
  std::vector<std::string> * warnings);

}  // namespace mantis_bag::detail
