// Finding and loading a middleware plugin.
#pragma once

#include <string>
#include <string_view>

#include "mantis_rmw/middleware.hpp"

namespace mantis::rmw {

/// Name used when MANTIS_RMW_IMPLEMENTATION is unset or empty.
inline constexpr std::string_view kDefaultImplementation = "cyclonedds";

/// The implementation named by MANTIS_RMW_IMPLEMENTATION (default "cyclonedds").
std::string implementation_from_environment();

/// Loads the plugin named by MANTIS_RMW_IMPLEMENTATION; see the overload.
Middleware& load_middleware();

/// Loads plugin `name` (e.g. "cyclonedds", "fastdds") once per process and
/// returns its Middleware, which lives until the process exits (plugins are
/// never unloaded: DDS libraries keep threads and atexit handlers).
///
/// The library libmantis_rmw_<name>.so is searched first in the directory of
/// libmantis_rmw.so itself, then by the dynamic loader's normal search
/// (LD_LIBRARY_PATH, runpath, system paths). It must export
///   extern "C" mantis::rmw::Middleware* mantis_rmw_create_middleware(std::uint32_t abi);
/// Throws std::runtime_error listing every place searched and the loader's
/// message when no such plugin loads, and when a different implementation
/// was already loaded in this process (one middleware per process).
Middleware& load_middleware(std::string_view name);

}  // namespace mantis::rmw
