// Copyright 2026 Mantis developers. Apache-2.0.
#include <gtest/gtest.h>
#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <fstream>
#include <sstream>
#include <thread>

#include "fake_prefix.hpp"
#include "mantis_container/launch_parser.hpp"
#include "mantis_container/supervisor.hpp"

namespace ml = mantis::launch;

namespace
{

ml::LaunchDescription parse(const FakePrefix & prefix, const std::string & yaml)
{
  ml::ParseOptions opts;
  opts.prefixes = {prefix.root.string()};
  return ml::parse_launch_file(prefix.write("t.launch.yaml", yaml), opts);
}

void interrupt_after(std::chrono::milliseconds delay)
{
  std::thread([delay] {
      std::this_thread::sleep_for(delay);
      ::kill(::getpid(), SIGINT);
    }).detach();
}

}  // namespace

TEST(Supervisor, PrefixesOutputAndReportsExitCodes)
{
  FakePrefix prefix;
  prefix.script("ok", "echo hello from ok; echo second line >&2");
  prefix.script("fails", "echo about to fail; exit 3");
  const auto d = parse(prefix, "launch:\n- node: {pkg: fakepkg, exec: ok, name: good}\n"
    "- node: {pkg: fakepkg, exec: fails}\n");
  std::ostringstream log;
  const int rc = ml::run_launch(d, {}, log);
  EXPECT_EQ(rc, 3);
  const std::string out = log.str();
  EXPECT_NE(out.find("[good] hello from ok\n"), std::string::npos) << out;
  EXPECT_NE(out.find("[good] second line\n"), std::string::npos) << out;
  EXPECT_NE(out.find("[fails] about to fail\n"), std::string::npos) << out;
  EXPECT_NE(out.find("]: died [exit code 3, cmd '"), std::string::npos) << out;
  EXPECT_NE(out.find("process[good-"), std::string::npos) << out;
}

TEST(Supervisor, RespawnsUntilShutdown)
{
  FakePrefix prefix;
  const std::string counter = (prefix.root / "count").string();
  prefix.script("flaky", "echo run >> " + counter + "; exit 1");
  const auto d = parse(prefix, "launch:\n- node: {pkg: fakepkg, exec: flaky, respawn: 'true', "
    "respawn_delay: 0.1}\n");
  std::thread watcher([&] {
      for (int i = 0; i < 200; ++i) {
        std::ifstream f(counter);
        int lines = 0;
        for (std::string l; std::getline(f, l);) {++lines;}
        if (lines >= 3) {break;}
        std::this_thread::sleep_for(std::chrono::milliseconds(20));
      }
      ::kill(::getpid(), SIGINT);
    });
  std::ostringstream log;
  const int rc = ml::run_launch(d, {}, log);
  watcher.join();
  EXPECT_EQ(rc, 1);
  std::ifstream f(counter);
  int runs = 0;
  for (std::string l; std::getline(f, l);) {++runs;}
  EXPECT_GE(runs, 3);
  EXPECT_NE(log.str().find("respawning flaky in 0.1 s"), std::string::npos) << log.str();
}

TEST(Supervisor, SigintShutsEverythingDownCleanly)
{
  FakePrefix prefix;
  prefix.script("server", "trap 'echo bye; exit 0' INT; echo up; while true; do sleep 0.05; done");
  const auto d = parse(prefix, "launch:\n- node: {pkg: fakepkg, exec: server, name: a}\n"
    "- node: {pkg: fakepkg, exec: server, name: b}\n");
  interrupt_after(std::chrono::milliseconds(600));
  std::ostringstream log;
  ml::SupervisorOptions opts;
  opts.shutdown_timeout_s = 3;
  const int rc = ml::run_launch(d, opts, log);
  EXPECT_EQ(rc, 0) << log.str();
  EXPECT_NE(log.str().find("[a] bye"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("[b] bye"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("shutting down"), std::string::npos);
}

// A process with on_exit: shutdown ends the launch when it finishes (a mission that is done),
// and the others are stopped cleanly.
TEST(Supervisor, OnExitShutdownStopsTheOthers)
{
  FakePrefix prefix;
  prefix.script("server", "trap 'echo bye; exit 0' INT; echo up; while true; do sleep 0.05; done");
  prefix.script("mission", "sleep 0.3; echo mission done");
  const auto d = parse(prefix, "launch:\n- node: {pkg: fakepkg, exec: server, name: helper}\n"
    "- node: {pkg: fakepkg, exec: mission, name: mission, on_exit: shutdown}\n");
  ASSERT_TRUE(d.processes[1].shutdown_on_exit);
  std::ostringstream log;
  ml::SupervisorOptions opts;
  opts.shutdown_timeout_s = 3;
  const int rc = ml::run_launch(d, opts, log);
  EXPECT_EQ(rc, 0) << log.str();
  EXPECT_NE(log.str().find("[mission] mission done"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("mission exited and has on_exit: shutdown"), std::string::npos) << log.str();
  EXPECT_NE(log.str().find("[helper] bye"), std::string::npos) << log.str();
}

TEST(Supervisor, EscalatesToSigkillWhenIgnored)
{
  FakePrefix prefix;
  prefix.script("stubborn", "trap '' INT TERM; while true; do sleep 0.05; done");
  const auto d = parse(prefix, "launch:\n- node: {pkg: fakepkg, exec: stubborn}\n");
  interrupt_after(std::chrono::milliseconds(300));
  std::ostringstream log;
  ml::SupervisorOptions opts;
  opts.shutdown_timeout_s = 0.3;
  const int rc = ml::run_launch(d, opts, log);
  EXPECT_EQ(rc, 128 + SIGKILL) << log.str();
  EXPECT_NE(log.str().find("sending SIGKILL"), std::string::npos) << log.str();
}
