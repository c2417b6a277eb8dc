// Copyright 2026 Mantis developers. Apache-2.0.
#include "mantis_container/supervisor.hpp"

#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>
#include <yaml-cpp/yaml.h>

#include <chrono>
#include <cstring>
#include <fstream>
#include <iostream>
#include <thread>
#include <vector>

namespace mantis::launch
{
namespace
{

int g_signal_pipe[2] = {-1, -1};

void on_signal(int sig)
{
  const char c = static_cast<char>(sig);
  [[maybe_unused]] ssize_t n = ::write(g_signal_pipe[1], &c, 1);
}

struct Child
{
  const ProcessDescription * desc = nullptr;
  std::vector<std::string> argv;
  pid_t pid = -1;
  int out_fd = -1;
  std::string pending;          // partial output line
  bool running = false;
  bool done = false;            // exited and not to be respawned
  double respawn_at = -1;       // steady seconds
};

double now_s()
{
  return std::chrono::duration<double>(std::chrono::steady_clock::now().time_since_epoch()).count();
}

std::string command_line(const Child & c)
{
  std::string s;
  for (const auto & a : c.argv) {s += (s.empty() ? "" : " ") + a;}
  return s;
}

bool start(Child & c, std::ostream & log)
{
  int fds[2];
  if (::pipe2(fds, O_CLOEXEC) != 0) {
    log << "[ERROR] [launch]: cannot create a pipe for " << c.desc->label() << ": "
        << std::strerror(errno) << std::endl;
    return false;
  }
  const pid_t pid = ::fork();
  if (pid < 0) {
    log << "[ERROR] [launch]: cannot fork " << c.desc->label() << ": " << std::strerror(errno)
        << std::endl;
    ::close(fds[0]);
    ::close(fds[1]);
    return false;
  }
  if (pid == 0) {
    ::setpgid(0, 0);   // own process group: the supervisor orders the shutdown
    ::dup2(fds[1], STDOUT_FILENO);
    ::dup2(fds[1], STDERR_FILENO);
    std::vector<char *> argv;
    for (auto & a : c.argv) {argv.push_back(a.data());}
    argv.push_back(nullptr);
    ::execv(argv[0], argv.data());
    std::fprintf(stderr, "cannot execute %s: %s\n", argv[0], std::strerror(errno));
    ::_exit(127);
  }
  ::close(fds[1]);
  ::fcntl(fds[0], F_SETFL, O_NONBLOCK);   // drain() reads until the pipe is empty
  c.pid = pid;
  c.out_fd = fds[0];
  c.running = true;
  c.respawn_at = -1;
  log << "[INFO] [launch]: process started with pid [" << pid << "]: " << c.desc->label()
      << std::endl;
  return true;
}

void flush_output(Child & c, std::ostream & log, bool all)
{
  std::size_t pos;
  while ((pos = c.pending.find('\n')) != std::string::npos) {
    log << "[" << c.desc->label() << "] " << c.pending.substr(0, pos) << "\n";
    c.pending.erase(0, pos + 1);
  }
  if (all && !c.pending.empty()) {
    log << "[" << c.desc->label() << "] " << c.pending << "\n";
    c.pending.clear();
  }
  log.flush();
}

void drain(Child & c, std::ostream & log)
{
  if (c.out_fd < 0) {return;}
  char buf[4096];
  while (true) {
    const ssize_t n = ::read(c.out_fd, buf, sizeof(buf));
    if (n > 0) {
      c.pending.append(buf, static_cast<std::size_t>(n));
      continue;
    }
    if (n == 0) {   // EOF
      ::close(c.out_fd);
      c.out_fd = -1;
    }
    break;
  }
  flush_output(c, log, c.out_fd < 0);
}

}  // namespace

std::string write_component_list(const ProcessDescription & container, const std::string & dir)
{
  YAML::Emitter e;
  e << YAML::BeginSeq;
  for (const ComposableNode & c : container.components) {
    e << YAML::BeginMap;
    e << YAML::Key << "package" << YAML::Value << c.package;
    e << YAML::Key << "plugin" << YAML::Value << c.plugin;
    e << YAML::Key << "library" << YAML::Value << c.library;
    e << YAML::Key << "name" << YAML::Value << c.name;
    e << YAML::Key << "namespace" << YAML::Value << c.namespace_;
    e << YAML::Key << "origin" << YAML::Value << c.origin;
    e << YAML::Key << "params" << YAML::Value << YAML::BeginSeq;
    for (const ParamEntry & p : c.params) {
      e << YAML::BeginMap;
      if (!p.file.empty()) {
        e << YAML::Key << "from" << YAML::Value << p.file;
      } else {
        e << YAML::Key << "name" << YAML::Value << p.name << YAML::Key << "value" << YAML::Value
          << p.value;
      }
      e << YAML::EndMap;
    }
    e << YAML::EndSeq;
    e << YAML::Key << "remaps" << YAML::Value << YAML::BeginSeq;
    for (const Remap & r : c.remaps) {
      e << YAML::BeginMap << YAML::Key << "from" << YAML::Value << r.from << YAML::Key << "to"
        << YAML::Value << r.to << YAML::EndMap;
    }
    e << YAML::EndSeq;
    e << YAML::Key << "extra_args" << YAML::Value << YAML::BeginMap;
    for (const auto & [k, v] : c.extra_args) {e << YAML::Key << k << YAML::Value << v;}
    e << YAML::EndMap;
    e << YAML::EndMap;
  }
  e << YAML::EndSeq;
  const std::string path = dir + "/mantis_launch_" + std::to_string(::getpid()) + "_" +
    container.label() + ".components.yaml";
  std::ofstream f(path);
  f << e.c_str() << "\n";
  if (!f) {throw LaunchError("cannot write the component list " + path);}
  return path;
}

int run_launch(const LaunchDescription & description, const SupervisorOptions & options,
  std::ostream & log)
{
  if (::pipe2(g_signal_pipe, O_CLOEXEC | O_NONBLOCK) != 0) {
    log << "[ERROR] [launch]: cannot create the signal pipe" << std::endl;
    return 1;
  }
  struct sigaction sa{};
  sa.sa_handler = on_signal;
  ::sigemptyset(&sa.sa_mask);
  ::sigaction(SIGINT, &sa, nullptr);
  ::sigaction(SIGTERM, &sa, nullptr);

  std::vector<Child> children(description.processes.size());
  for (std::size_t i = 0; i < children.size(); ++i) {
    Child & c = children[i];
    c.desc = &description.processes[i];
    c.argv.push_back(c.desc->path);
    for (const std::string & a : c.desc->arguments()) {c.argv.push_back(a);}
    if (c.desc->is_container) {
      // The component list goes before --ros-args (container options).
      const std::string list = write_component_list(*c.desc, options.run_dir);
      c.argv.insert(c.argv.begin() + 1, {"--load-components", list});
    }
  }
  for (Child & c : children) {
    if (!start(c, log)) {c.done = true;}
  }

  int result = 0;
  bool shutting_down = false;
  double shutdown_started = 0;
  int signals_sent = 0;
  while (true) {
    bool any_alive = false, any_pending = false;
    for (const Child & c : children) {
      any_alive = any_alive || c.running;
      any_pending = any_pending || (!c.done && !c.running);
    }
    if (!any_alive && (!any_pending || shutting_down)) {break;}

    std::vector<pollfd> fds;
    fds.push_back({g_signal_pipe[0], POLLIN, 0});
    for (const Child & c : children) {
      if (c.out_fd >= 0) {fds.push_back({c.out_fd, POLLIN, 0});}
    }
    ::poll(fds.data(), fds.size(), 100);
    char sig = 0;
    while (::read(g_signal_pipe[0], &sig, 1) == 1) {
      if (!shutting_down) {
        log << "[WARNING] [launch]: signal " << static_cast<int>(sig)
            << " received, shutting down" << std::endl;
        shutting_down = true;
        shutdown_started = now_s();
      }
    }
    for (Child & c : children) {drain(c, log);}

    // Reap exits.
    for (Child & c : children) {
      if (!c.running) {continue;}
      int status = 0;
      if (::waitpid(c.pid, &status, WNOHANG) != c.pid) {continue;}
      c.running = false;
      drain(c, log);
      int code = 0;
      std::string how;
      if (WIFEXITED(status)) {
        code = WEXITSTATUS(status);
        how = "exit code " + std::to_string(code);
      } else if (WIFSIGNALED(status)) {
        code = 128 + WTERMSIG(status);
        how = "killed by signal " + std::to_string(WTERMSIG(status));
      }
      const bool clean = code == 0 || (shutting_down && (code == 128 + SIGINT ||
        code == 128 + SIGTERM || code == 130 || code == 143));
      if (clean) {
        log << "[INFO] [launch]: process[" << c.desc->label() << "-" << c.pid
            << "]: finished cleanly" << (code ? " (" + how + ")" : std::string()) << std::endl;
      } else {
        log << "[ERROR] [launch]: process[" << c.desc->label() << "-" << c.pid
            << "]: died [" << how << ", cmd '" << command_line(c) << "']" << std::endl;
        if (result == 0) {result = code;}
      }
      if (c.desc->respawn && !shutting_down) {
        c.respawn_at = now_s() + c.desc->respawn_delay;
        log << "[INFO] [launch]: respawning " << c.desc->label() << " in " << c.desc->respawn_delay
            << " s" << std::endl;
      } else {
        c.done = true;
        if (c.desc->shutdown_on_exit && !shutting_down) {
          log << "[INFO] [launch]: " << c.desc->label() << " exited and has on_exit: shutdown; "
              << "shutting down" << std::endl;
          shutting_down = true;
          shutdown_started = now_s();
        }
      }
    }
    // Respawns.
    for (Child & c : children) {
      if (!c.running && !c.done && c.respawn_at >= 0 && now_s() >= c.respawn_at && !shutting_down) {
        if (!start(c, log)) {c.done = true;}
      }
    }
    // Orderly shutdown: SIGINT in reverse start order, then SIGTERM, then SIGKILL.
    if (shutting_down) {
      const double waited = now_s() - shutdown_started;
      const int stage = waited < options.shutdown_timeout_s ? 1 :
        (waited < 2 * options.shutdown_timeout_s ? 2 : 3);
      if (stage > signals_sent) {
        const int to_send = stage == 1 ? SIGINT : (stage == 2 ? SIGTERM : SIGKILL);
        for (auto it = children.rbegin(); it != children.rend(); ++it) {
          if (it->running) {::kill(-it->pid, to_send);}
        }
        if (stage > 1) {
          log << "[WARNING] [launch]: processes still running after " << waited
              << " s, sending " << (to_send == SIGTERM ? "SIGTERM" : "SIGKILL") << std::endl;
        }
        signals_sent = stage;
      }
      for (Child & c : children) {
        if (!c.running) {c.done = true;}
      }
    }
  }
  ::close(g_signal_pipe[0]);
  ::close(g_signal_pipe[1]);
  ::signal(SIGINT, SIG_DFL);
  ::signal(SIGTERM, SIG_DFL);
  return result;
}

}  // namespace mantis::launch
