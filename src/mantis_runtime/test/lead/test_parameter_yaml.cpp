// Copyright 2026 Mantis developers. Apache-2.0.
#include <gtest/gtest.h>

#include <fstream>
#include <string>

#include "mantis_runtime/parameter_yaml.hpp"

using mantis::Parameter;
using mantis::ParameterValue;

namespace
{

ParameterValue find(const std::vector<Parameter> & ps, const std::string & name)
{
  for (const auto & p : ps) {
    if (p.name == name) {return p.value;}
  }
  ADD_FAILURE() << "no parameter " << name;
  return {};
}

std::string error_of(const std::string & yaml, const std::string & node = "/a")
{
  try {
    mantis::parse_parameter_yaml(yaml, node, "test.yaml");
  } catch (const mantis::ParameterFileError & e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST(ParameterYaml, NodePatterns)
{
  EXPECT_TRUE(mantis::node_pattern_matches("/**", "/a/b/c"));
  EXPECT_TRUE(mantis::node_pattern_matches("/**", "/c"));
  EXPECT_TRUE(mantis::node_pattern_matches("driver", "/driver"));
  EXPECT_FALSE(mantis::node_pattern_matches("driver", "/scanner/driver"));
  EXPECT_TRUE(mantis::node_pattern_matches("/scanner/driver", "/scanner/driver"));
  EXPECT_TRUE(mantis::node_pattern_matches("scanner/driver", "/scanner/driver"));
  EXPECT_TRUE(mantis::node_pattern_matches("/scanner/*", "/scanner/driver"));
  EXPECT_FALSE(mantis::node_pattern_matches("/scanner/*", "/scanner/x/driver"));
  EXPECT_TRUE(mantis::node_pattern_matches("/**/driver", "/scanner/x/driver"));
  EXPECT_TRUE(mantis::node_pattern_matches("/**/driver", "/driver"));
  EXPECT_FALSE(mantis::node_pattern_matches("/**/driver", "/scanner/fusion"));
}

TEST(ParameterYaml, TypesNestingAndPrecedence)
{
  const std::string yaml = R"(
/**:
  ros__parameters:
    use_sim_time: true
    rate: 10
/scanner/driver:
  ros__parameters:
    rate: 30.0
    name: driver
    quoted: '42'
    frames: [1, 2, 3]
    gains: [1, 2.5]
    flags: [true, false]
    topics: [a, b]
    stage:
      axis: [0.0, 1.0, 0.0]
      offset: -0.5
other:
  ros__parameters:
    rate: 1
)";
  const auto ps = mantis::parse_parameter_yaml(yaml, "/scanner/driver", "test.yaml");
  EXPECT_EQ(find(ps, "use_sim_time"), ParameterValue(true));
  EXPECT_EQ(find(ps, "rate"), ParameterValue(30.0));   // the specific section wins
  EXPECT_EQ(find(ps, "name"), ParameterValue("driver"));
  EXPECT_EQ(find(ps, "quoted"), ParameterValue("42"));
  EXPECT_EQ(find(ps, "frames"), ParameterValue(std::vector<int64_t>{1, 2, 3}));
  EXPECT_EQ(find(ps, "gains"), ParameterValue(std::vector<double>{1.0, 2.5}));
  EXPECT_EQ(find(ps, "flags"), ParameterValue(std::vector<bool>{true, false}));
  EXPECT_EQ(find(ps, "topics"), ParameterValue(std::vector<std::string>{"a", "b"}));
  EXPECT_EQ(find(ps, "stage.axis"), ParameterValue(std::vector<double>{0.0, 1.0, 0.0}));
  EXPECT_EQ(find(ps, "stage.offset"), ParameterValue(-0.5));
  const auto root = mantis::parse_parameter_yaml(yaml, "/other", "test.yaml");
  EXPECT_EQ(find(root, "rate"), ParameterValue(int64_t{1}));
}

TEST(ParameterYaml, ErrorsNameFileLineAndKey)
{
  EXPECT_EQ(error_of("/a:\n  ros__parameters:\n    x: [1, 'a', true]\n"),
    "test.yaml:3: parameter 'x': array mixes types (all elements must be bool, integer, double or string)");
  EXPECT_EQ(error_of("/a:\n  params:\n    x: 1\n"),
    "test.yaml:1: node entry '/a' must contain 'ros__parameters'");
  EXPECT_NE(error_of("/a:\n  ros__parameters:\n    x: [1, 2\n").find("test.yaml:"),
    std::string::npos);
  EXPECT_NE(error_of("/a:\n  ros__parameters:\n    x: []\n").find("empty array"),
    std::string::npos);
  EXPECT_NE(error_of("/a:\n  ros__parameters:\n    x:\n").find("has no value"), std::string::npos);
  // A bad value is reported even in a section that does not select this node.
  EXPECT_NE(error_of("/b:\n  ros__parameters:\n    x: [1, a]\n").find("mixes types"),
    std::string::npos);
  try {
    mantis::load_parameter_file("/nonexistent/params.yaml", "/a");
    FAIL();
  } catch (const mantis::ParameterFileError & e) {
    EXPECT_STREQ(e.what(), "/nonexistent/params.yaml: cannot open parameter file");
  }
}

TEST(ParameterYaml, CommandLineValues)
{
  EXPECT_EQ(mantis::parse_parameter_value("true"), ParameterValue(true));
  EXPECT_EQ(mantis::parse_parameter_value("3"), ParameterValue(int64_t{3}));
  EXPECT_EQ(mantis::parse_parameter_value("2.5"), ParameterValue(2.5));
  EXPECT_EQ(mantis::parse_parameter_value("'3'"), ParameterValue("3"));
  EXPECT_EQ(mantis::parse_parameter_value("[1, 2]"), ParameterValue(std::vector<int64_t>{1, 2}));
  EXPECT_EQ(mantis::parse_parameter_value("camera"), ParameterValue("camera"));
}
