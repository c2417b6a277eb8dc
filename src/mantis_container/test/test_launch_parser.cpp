// Copyright 2026 Mantis developers. Apache-2.0.
#include <gtest/gtest.h>

#include <cstdlib>
#include <string>

#include "fake_prefix.hpp"
#include "mantis_container/launch_parser.hpp"

using mantis::launch::LaunchError;
using mantis::launch::ParseOptions;

namespace
{

class LaunchParser : public ::testing::Test
{
protected:
  void SetUp() override
  {
    prefix.script("talker", "echo hi");
    prefix.script("mantis_container", "exit 0");
    opts.prefixes = {prefix.root.string()};
    ::setenv("MANTIS_TEST_ENV", "from_env", 1);
  }
  std::string error_of(const std::string & yaml, const ParseOptions * o = nullptr)
  {
    const std::string f = prefix.write("bad.launch.yaml", yaml);
    try {
      mantis::launch::parse_launch_file(f, o ? *o : opts);
    } catch (const LaunchError & e) {
      std::string msg = e.what();
      return msg.substr(msg.find("bad.launch.yaml"));
    }
    return "no error";
  }
  FakePrefix prefix;
  ParseOptions opts;
};

}  // namespace

TEST_F(LaunchParser, ResolvesArgsSubstitutionsGroupsAndIncludes)
{
  prefix.write("share/fakepkg/sub.launch.yaml", R"(launch:
- arg: {name: rate, default: "5"}
- node: {pkg: fakepkg, exec: talker, name: sub_talker, param: [{name: rate, value: $(var rate)}]}
)");
  prefix.write("share/fakepkg/params.yaml", "/**:\n  ros__parameters: {a: 1}\n");
  const std::string f = prefix.write("main.launch.yaml", R"(launch:
- arg: {name: world, default: office4.yaml, description: the world}
- let: {name: ns, value: robot}
- node:
    pkg: fakepkg
    exec: talker
    name: talker
    namespace: top
    param:
    - {name: world, value: $(arg world)}
    - {name: gains, value: [1, 2]}
    - {from: $(find-pkg-share fakepkg)/params.yaml}
    remap: [{from: chatter, to: /talk}]
    respawn: "true"
    respawn_delay: 0.5
    args: --verbose
- group:
    children:
    - push-ros-namespace: {namespace: $(var ns)}
    - include: {file: $(find-pkg-share fakepkg)/sub.launch.yaml, arg: [{name: rate, value: "20"}]}
    - node_container:
        pkg: fakepkg
        exec: mantis_container
        name: perception
        composable_node:
        - pkg: fakepkg
          plugin: fake::Camera
          name: camera
          namespace: sensors
          extra_arg: [{name: use_intra_process_comms, value: "true"}]
- node: {pkg: fakepkg, exec: talker, name: env_user, param: [{name: e, value: $(env MANTIS_TEST_ENV)}, {name: d, value: $(env MANTIS_NOT_SET fallback)}]}
)");
  opts.args["world"] = "custom.yaml";
  const auto d = mantis::launch::parse_launch_file(f, opts);
  ASSERT_EQ(d.processes.size(), 4u);
  EXPECT_EQ(d.args.at("world"), "custom.yaml");
  const auto & talker = d.processes[0];
  EXPECT_EQ(talker.path, (prefix.root / "lib/fakepkg/talker").string());
  EXPECT_EQ(talker.namespace_, "/top");
  EXPECT_TRUE(talker.respawn);
  EXPECT_DOUBLE_EQ(talker.respawn_delay, 0.5);
  const std::vector<std::string> expected{"--verbose", "--ros-args", "-r", "__node:=talker", "-r",
    "__ns:=/top", "-p", "world:=custom.yaml", "-p", "gains:=[1, 2]", "--params-file",
    (prefix.root / "share/fakepkg/params.yaml").string(), "-r", "chatter:=/talk"};
  EXPECT_EQ(talker.arguments(), expected);
  const auto & sub = d.processes[1];
  EXPECT_EQ(sub.name, "sub_talker");
  EXPECT_EQ(sub.namespace_, "/robot");          // pushed by the group around the include
  EXPECT_EQ(sub.params.at(0).value, "20");      // include arg overrides the default
  const auto & container = d.processes[2];
  ASSERT_TRUE(container.is_container);
  ASSERT_EQ(container.components.size(), 1u);
  EXPECT_EQ(container.components[0].library, (prefix.root / "lib/libfake_components.so").string());
  EXPECT_EQ(container.components[0].namespace_, "/robot/sensors");
  EXPECT_EQ(container.components[0].extra_args.at("use_intra_process_comms"), "true");
  EXPECT_EQ(d.processes[3].namespace_, "");     // the group's namespace ended with it
  EXPECT_EQ(d.processes[3].params.at(0).value, "from_env");
  EXPECT_EQ(d.processes[3].params.at(1).value, "fallback");
}

TEST_F(LaunchParser, RejectsBadFilesWithFileLineAndReason)
{
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, colour: red}\n"),
    "bad.launch.yaml:2: unknown attribute 'colour' in 'node' (expected one of: args, exec, if, "
    "name, namespace, on_exit, output, param, pkg, remap, respawn, respawn_delay, unless)");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, on_exit: restart}\n"),
    "bad.launch.yaml:2: 'on_exit' supports only 'shutdown', got 'restart'");
  EXPECT_EQ(error_of("launch:\n- node:\n    pkg: fakepkg\n"),
    "bad.launch.yaml:3: 'node' is missing the required attribute 'exec'");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: [oops\n").substr(0, 19),
    "bad.launch.yaml:3: ");
  EXPECT_EQ(error_of("launch:\n- nodes: {}\n"),
    "bad.launch.yaml:2: unknown launch entry 'nodes' (expected arg, let, include, group, "
    "push-ros-namespace, node, node_container or load_composable_node)");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: nope}\n").substr(0, 69),
    "bad.launch.yaml:2: executable 'nope' not found in package 'fakepkg' (");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: ghost, exec: talker}\n"),
    "bad.launch.yaml:2: package 'ghost' not found in any prefix (source install/setup.bash?)");
  EXPECT_EQ(error_of("launch:\n- node_container:\n    pkg: fakepkg\n    exec: mantis_container\n"
    "    name: c\n    composable_node:\n    - {pkg: fakepkg, plugin: fake::Lidar}\n"),
    "bad.launch.yaml:7: plugin 'fake::Lidar' is not registered by package 'fakepkg' "
    "(it registers: fake::Camera, fake::Detector)");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, name: $(arg who)}\n"),
    "bad.launch.yaml:2: $(arg who): no argument or variable 'who' is declared before this point");
  EXPECT_EQ(error_of("launch:\n- arg: {name: must}\n"),
    "bad.launch.yaml:2: launch argument 'must' has no default and was not given (pass "
    "must:=VALUE)");
  ParseOptions extra = opts;
  extra.args["typo"] = "1";
  EXPECT_EQ(error_of("launch:\n- arg: {name: world, default: x}\n", &extra),
    "bad.launch.yaml: unknown launch argument 'typo' (declared: world)");
  EXPECT_EQ(error_of("node: {}\n"),
    "bad.launch.yaml:1: a launch file is a mapping with the single key 'launch'");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, respawn: maybe}\n"),
    "bad.launch.yaml:2: 'respawn' must be true or false, got 'maybe'");
}

// load_composable_node places components into a container declared anywhere in the description,
// so moving a component between containers (and so between processes) is a one-line change.
TEST_F(LaunchParser, LoadComposableNodeTargetsAContainerOfTheDescription)
{
  const std::string f = prefix.write("move.launch.yaml", R"(launch:
- arg: {name: detector_container, default: /perception}
- node_container:
    pkg: fakepkg
    exec: mantis_container
    name: perception
    composable_node:
    - {pkg: fakepkg, plugin: fake::Camera, name: camera}
- group:
    children:
    - push-ros-namespace: {namespace: robot}
    - node_container: {pkg: fakepkg, exec: mantis_container, name: detection}
- load_composable_node:
    target: $(arg detector_container)
    composable_node:
    - {pkg: fakepkg, plugin: fake::Detector, name: detector, param: [{name: threshold, value: "0.5"}]}
)");
  auto d = mantis::launch::parse_launch_file(f, opts);
  ASSERT_EQ(d.processes.size(), 2u);
  ASSERT_EQ(d.processes[0].components.size(), 2u);
  EXPECT_EQ(d.processes[0].components[1].plugin, "fake::Detector");
  EXPECT_EQ(d.processes[0].components[1].params.at(0).value, "0.5");
  EXPECT_TRUE(d.processes[1].components.empty());

  opts.args["detector_container"] = "/robot/detection";
  d = mantis::launch::parse_launch_file(f, opts);
  ASSERT_EQ(d.processes[0].components.size(), 1u);
  ASSERT_EQ(d.processes[1].components.size(), 1u);
  EXPECT_EQ(d.processes[1].components[0].name, "detector");

  EXPECT_EQ(error_of("launch:\n- node_container: {pkg: fakepkg, exec: mantis_container, name: c}\n"
    "- load_composable_node:\n    target: /elsewhere\n    composable_node: [{pkg: fakepkg, "
    "plugin: fake::Camera}]\n"),
    "bad.launch.yaml:4: load_composable_node target '/elsewhere' is not a node_container of this "
    "launch (containers: /c); to load into a running container use 'mantis component load'");
  EXPECT_EQ(error_of("launch:\n- load_composable_node: {target: /c}\n"),
    "bad.launch.yaml:2: 'load_composable_node' is missing the required attribute 'composable_node'");
}

// One launch file, one host's part of it: `if:` / `unless:` with $(equals ...) pick the entries.
TEST_F(LaunchParser, IfAndUnlessSelectTheEntriesOfOneHost)
{
  const std::string f = prefix.write("hosts.launch.yaml", R"(launch:
- arg: {name: host, default: all, choices: [all, perception, detector]}
- node_container:
    pkg: fakepkg
    exec: mantis_container
    name: perception
    unless: $(equals $(arg host) detector)
    composable_node:
    - {pkg: fakepkg, plugin: fake::Camera, name: camera}
- node_container:
    pkg: fakepkg
    exec: mantis_container
    name: detection
    unless: $(equals $(arg host) perception)
- load_composable_node:
    target: /detection
    unless: $(equals $(arg host) perception)
    composable_node:
    - {pkg: fakepkg, plugin: fake::Detector, name: detector}
- group:
    if: $(not-equals $(arg host) all)
    children:
    - node: {pkg: fakepkg, exec: talker, name: host_marker}
)");
  auto names = [&](const std::string & host) {
      opts.args["host"] = host;
      std::string out;
      for (const auto & p : mantis::launch::parse_launch_file(f, opts).processes) {
        out += (out.empty() ? "" : " ") + p.name + "[" + std::to_string(p.components.size()) + "]";
      }
      return out;
    };
  EXPECT_EQ(names("all"), "perception[1] detection[1]");
  EXPECT_EQ(names("perception"), "perception[1] host_marker[0]");
  EXPECT_EQ(names("detector"), "detection[1] host_marker[0]");
  opts.args["host"] = "detectr";
  EXPECT_EQ(error_of(std::string(R"(launch:
- arg: {name: host, default: all, choices: [all, perception, detector]}
)"), &opts), "bad.launch.yaml:2: launch argument 'host' is 'detectr'; expected one of: all, perception, detector");
  opts.args.clear();

  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, if: maybe}\n"),
    "bad.launch.yaml:2: 'if' must be true or false, got 'maybe'");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, if: 'true', unless: 'true'}\n"),
    "bad.launch.yaml:2: an entry takes 'if' or 'unless', not both");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, if: '$(equals a)'}\n"),
    "bad.launch.yaml:2: $(equals A B) takes two words (write an empty one as '')");
  EXPECT_EQ(error_of("launch:\n- node: {pkg: fakepkg, exec: talker, unless: \"$(equals '' '')\"}\n"
    "- node: {pkg: fakepkg, exec: talker, name: kept, if: \"$(not-equals x '')\"}\n"), "no error");
}
