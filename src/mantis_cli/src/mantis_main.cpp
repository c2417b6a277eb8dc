// Copyright 2026 Mantis developers. Apache-2.0.
// The `mantis` command. Like git, it is a thin dispatcher: `mantis VERB ARGS...` runs the
// executable `mantis-VERB` found on PATH with ARGS, so every package ships its own verbs.
// `mantis bench AREA ARGS...` runs `mantis-bench-AREA`. `mantis --help` lists what it finds.
#include <dirent.h>
#include <sys/stat.h>
#include <unistd.h>

#include <cerrno>
#include <cstdlib>
#include <cstring>
#include <iostream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace
{

std::vector<std::string> path_dirs()
{
  std::vector<std::string> dirs;
  const char * path = std::getenv("PATH");
  std::stringstream ss(path ? path : "");
  std::string d;
  while (std::getline(ss, d, ':')) {
    if (!d.empty()) {dirs.push_back(d);}
  }
  return dirs;
}

bool is_executable(const std::string & file)
{
  struct stat st{};
  return ::stat(file.c_str(), &st) == 0 && S_ISREG(st.st_mode) && ::access(file.c_str(), X_OK) == 0;
}

// Names after `prefix` of executables on PATH called prefix + NAME.
std::set<std::string> find_commands(const std::string & prefix)
{
  std::set<std::string> out;
  for (const std::string & dir : path_dirs()) {
    DIR * d = ::opendir(dir.c_str());
    if (d == nullptr) {continue;}
    while (dirent * e = ::readdir(d)) {
      const std::string name = e->d_name;
      if (name.size() > prefix.size() && name.compare(0, prefix.size(), prefix) == 0 &&
        is_executable(dir + "/" + name))
      {
        out.insert(name.substr(prefix.size()));
      }
    }
    ::closedir(d);
  }
  return out;
}

void print_help()
{
  std::cout <<
    "usage: mantis VERB [ARGS...]        run the verb (the executable mantis-VERB on PATH)\n"
    "       mantis bench AREA [--json]   run a benchmark (mantis-bench-AREA)\n"
    "       mantis VERB --help           help of one verb\n\n"
    "Mantis is a perception-and-manipulation stack that speaks ROS 2's conventions; its\n"
    "verbs mirror ros2cli's (topic, node, param, service, interface, component, bag, launch).\n\n"
    "Verbs found on PATH:\n";
  std::set<std::string> verbs = find_commands("mantis-");
  bool any = false;
  for (const std::string & v : verbs) {
    if (v.rfind("bench-", 0) == 0) {continue;}
    std::cout << "  " << v << "\n";
    any = true;
  }
  if (!any) {std::cout << "  (none: source install/setup.bash of the workspace)\n";}
  std::cout << "\nBenchmark areas (mantis bench AREA):\n";
  any = false;
  for (const std::string & a : find_commands("mantis-bench-")) {
    std::cout << "  " << a << "\n";
    any = true;
  }
  if (!any) {std::cout << "  (none found)\n";}
}

int run(const std::string & command, int argc, char ** argv, int first_arg)
{
  std::vector<char *> args;
  args.push_back(const_cast<char *>(command.c_str()));
  for (int i = first_arg; i < argc; ++i) {args.push_back(argv[i]);}
  args.push_back(nullptr);
  ::execvp(command.c_str(), args.data());
  if (errno == ENOENT) {
    return -1;
  }
  std::cerr << "mantis: cannot run " << command << ": " << std::strerror(errno) << "\n";
  return 126;
}

}  // namespace

int main(int argc, char ** argv)
{
  if (argc < 2 || std::strcmp(argv[1], "--help") == 0 || std::strcmp(argv[1], "-h") == 0 ||
    std::strcmp(argv[1], "help") == 0)
  {
    print_help();
    return argc < 2 ? 2 : 0;
  }
  const std::string verb = argv[1];
  if (verb == "bench") {
    if (argc < 3 || argv[2][0] == '-') {
      std::cerr << "usage: mantis bench AREA [--json]\nareas:";
      for (const std::string & a : find_commands("mantis-bench-")) {std::cerr << " " << a;}
      std::cerr << "\n";
      return 2;
    }
    const std::string area = argv[2];
    if (run("mantis-bench-" + area, argc, argv, 3) == -1) {
      std::cerr << "mantis: unknown benchmark area '" << area << "' (no mantis-bench-" << area
                << " on PATH); areas:";
      for (const std::string & a : find_commands("mantis-bench-")) {std::cerr << " " << a;}
      std::cerr << "\n";
    }
    return 127;
  }
  if (run("mantis-" + verb, argc, argv, 2) == -1) {
    std::cerr << "mantis: '" << verb << "' is not a mantis verb (no mantis-" << verb
              << " on PATH). See 'mantis --help'.\n";
  }
  return 127;
}
