// For plugin authors: the entry point a libmantis_rmw_<name>.so exports.
#pragma once

#include <cstdint>

#include "mantis_rmw/middleware.hpp"

namespace mantis::rmw {

/// Bumped whenever the classes in middleware.hpp change layout or virtuals.
inline constexpr std::uint32_t kPluginAbiVersion = 3;  // 2: Writer::write_in_place, Reader::take_in_place; 3: Writer::flush

/// Symbol name looked up by the loader.
inline constexpr const char* kPluginFactorySymbol = "mantis_rmw_create_middleware";

}  // namespace mantis::rmw

/// Signature of the factory: returns a new Middleware (owned by the loader,
/// never deleted) or nullptr when `abi` differs from the plugin's
/// kPluginAbiVersion.
using MantisRmwFactory = mantis::rmw::Middleware* (*)(std::uint32_t abi);
