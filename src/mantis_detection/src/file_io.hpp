// Writing a whole text file with an error that names it (model_set.cpp, scene_dataset.cpp,
// detect_cli.cpp). Internal to the package.
#pragma once

#include <fstream>
#include <stdexcept>
#include <string>

namespace mantis::detection
{

/// Writes `text` to `path` (replacing it); throws std::runtime_error "cannot write 'PATH'".
inline void write_text(const std::string & path, const std::string & text)
{
  std::ofstream f(path);
  f << text;
  if (!f) {
    throw std::runtime_error("cannot write '" + path + "'");
  }
}

}  // namespace mantis::detection
