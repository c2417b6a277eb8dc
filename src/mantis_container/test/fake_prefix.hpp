// Copyright 2026 Mantis developers. Apache-2.0.
// A throw-away install prefix with a package, executables and a component index, for tests.
#ifndef FAKE_PREFIX_HPP_
#define FAKE_PREFIX_HPP_

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

struct FakePrefix
{
  std::filesystem::path root;

  FakePrefix()
  {
    char tmpl[] = "/tmp/mantis_launch_test_XXXXXX";
    root = ::mkdtemp(tmpl);
    std::filesystem::create_directories(root / "share/fakepkg");
    std::filesystem::create_directories(root / "lib/fakepkg");
    std::filesystem::create_directories(root / "share/ament_index/resource_index/mantis_components");
    write("share/fakepkg/package.xml", "<package/>\n");
    write("share/ament_index/resource_index/mantis_components/fakepkg",
      "fake::Camera;lib/libfake_components.so\nfake::Detector;lib/libfake_components.so\n");
  }
  ~FakePrefix() {std::filesystem::remove_all(root);}

  std::string write(const std::string & rel, const std::string & text, bool exec = false) const
  {
    const auto p = root / rel;
    std::filesystem::create_directories(p.parent_path());
    std::ofstream(p) << text;
    if (exec) {::chmod(p.c_str(), 0755);}
    return p.string();
  }
  std::string script(const std::string & name, const std::string & body) const
  {
    return write("lib/fakepkg/" + name, "#!/bin/sh\n" + body + "\n", true);
  }
};

#endif  // FAKE_PREFIX_HPP_
