#include "mantis_rmw/loader.hpp"

#include <dlfcn.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <mutex>
#include <stdexcept>
#include <string>
#include <vector>

#include "mantis_rmw/plugin.hpp"

namespace mantis::rmw {

namespace {

struct Loaded {
  std::string name;
  Middleware* middleware = nullptr;  // intentionally never deleted (see loader.hpp)
};

std::mutex& loader_mutex() {
  static std::mutex m;
  return m;
}

Loaded& loaded() {
  static Loaded l;
  return l;
}

// Directory holding libmantis_rmw.so (this code), found through dladdr.
std::string own_library_directory() {
  Dl_info info{};
  if (dladdr(reinterpret_cast<void*>(&own_library_directory), &info) == 0 || info.dli_fname == nullptr) {
    return {};
  }
  std::error_code ec;
  auto path = std::filesystem::weakly_canonical(std::filesystem::path(info.dli_fname), ec);
  if (ec) {
    path = std::filesystem::path(info.dli_fname);
  }
  return path.parent_path().string();
}

bool valid_name(std::string_view name) {
  if (name.empty()) {
    return false;
  }
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_';
    if (!ok) {
      return false;
    }
  }
  return true;
}

// Names of the libmantis_rmw_<name>.so files in `dir`, sorted, comma-separated.
std::string plugins_in(const std::string& dir) {
  if (dir.empty()) {
    return "(none)";
  }
  std::vector<std::string> found;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(dir, ec)) {
    const std::string file = entry.path().filename().string();
    const std::string prefix = "libmantis_rmw_";
    const std::string suffix = ".so";
    if (file.size() > prefix.size() + suffix.size() && file.compare(0, prefix.size(), prefix) == 0 &&
        file.compare(file.size() - suffix.size(), suffix.size(), suffix) == 0) {
      found.push_back(file.substr(prefix.size(), file.size() - prefix.size() - suffix.size()));
    }
  }
  std::sort(found.begin(), found.end());
  std::string names;
  for (const auto& n : found) {
    names += (names.empty() ? "" : ", ") + n;
  }
  return names.empty() ? "(none)" : names;
}

Middleware* open_plugin(const std::string& name) {
  const std::string file = "libmantis_rmw_" + name + ".so";
  std::vector<std::string> tried;
  void* handle = nullptr;

  const std::string own_dir = own_library_directory();
  if (!own_dir.empty()) {
    const std::string candidate = own_dir + "/" + file;
    if (std::filesystem::exists(candidate)) {
      handle = dlopen(candidate.c_str(), RTLD_NOW | RTLD_LOCAL);
      if (handle == nullptr) {
        tried.push_back(candidate + " (" + dlerror() + ")");
      }
    } else {
      tried.push_back(candidate + " (no such file)");
    }
  }
  if (handle == nullptr) {
    handle = dlopen(file.c_str(), RTLD_NOW | RTLD_LOCAL);
    if (handle == nullptr) {
      const char* ld = std::getenv("LD_LIBRARY_PATH");
      tried.push_back(file + " via the dynamic loader (LD_LIBRARY_PATH='" + (ld ? ld : "") +
                      "', runpath, system paths): " + dlerror());
    }
  }
  if (handle == nullptr) {
    std::string msg = "mantis_rmw: cannot load middleware implementation '" + name +
                      "' (MANTIS_RMW_IMPLEMENTATION). Searched:";
    for (const auto& t : tried) {
      msg += "\n  " + t;
    }
    msg += "\nImplementations found next to libmantis_rmw.so: " + plugins_in(own_dir);
    throw std::runtime_error(msg);
  }
  dlerror();
  void* sym = dlsym(handle, kPluginFactorySymbol);
  if (sym == nullptr) {
    const char* err = dlerror();
    throw std::runtime_error("mantis_rmw: " + file + " does not export " + kPluginFactorySymbol + ": " +
                             (err ? err : "symbol is null"));
  }
  auto factory = reinterpret_cast<MantisRmwFactory>(sym);
  Middleware* mw = factory(kPluginAbiVersion);
  if (mw == nullptr) {
    throw std::runtime_error("mantis_rmw: " + file + " refused plugin ABI version " +
                             std::to_string(kPluginAbiVersion) + " (built against another mantis_rmw)");
  }
  return mw;
}

}  // namespace

std::string implementation_from_environment() {
  const char* v = std::getenv("MANTIS_RMW_IMPLEMENTATION");
  if (v == nullptr || *v == '\0') {
    return std::string(kDefaultImplementation);
  }
  return v;
}

Middleware& load_middleware() { return load_middleware(implementation_from_environment()); }

Middleware& load_middleware(std::string_view name) {
  if (!valid_name(name)) {
    throw std::runtime_error("mantis_rmw: invalid middleware implementation name '" + std::string(name) +
                             "' (MANTIS_RMW_IMPLEMENTATION): expected letters, digits or '_'");
  }
  std::lock_guard<std::mutex> lock(loader_mutex());
  Loaded& l = loaded();
  if (l.middleware != nullptr) {
    if (l.name != name) {
      throw std::runtime_error("mantis_rmw: middleware '" + l.name + "' is already loaded in this process; cannot also load '" +
                               std::string(name) + "' (one middleware per process)");
    }
    return *l.middleware;
  }
  l.middleware = open_plugin(std::string(name));
  l.name = std::string(name);
  return *l.middleware;
}

}  // namespace mantis::rmw
