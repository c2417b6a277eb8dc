// Copyright 2026 Mantis developers. Apache-2.0.
#include <gtest/gtest.h>

#include "mantis_runtime/parameter_value.hpp"

using mantis::ParameterDescriptor;
using mantis::ParameterType;
using mantis::ParameterValue;

TEST(ParameterValue, TypesAndText)
{
  EXPECT_EQ(ParameterValue(true).type(), ParameterType::kBool);
  EXPECT_EQ(ParameterValue(3).type(), ParameterType::kInteger);
  EXPECT_EQ(ParameterValue(2.5).type(), ParameterType::kDouble);
  EXPECT_EQ(ParameterValue("x").type(), ParameterType::kString);
  EXPECT_EQ(ParameterValue(std::vector<double>{1.0, 2.5}).to_string(), "[1.0, 2.5]");
  EXPECT_EQ(ParameterValue(std::vector<std::string>{"a"}).to_string(), "['a']");
  EXPECT_EQ(ParameterValue().type(), ParameterType::kNotSet);
  EXPECT_EQ(ParameterValue(4).get<double>(), 4.0);   // integers read as doubles, as rclcpp
  EXPECT_THROW(ParameterValue("x").get<int64_t>(), std::invalid_argument);
}

TEST(ParameterValue, MessageRoundTrip)
{
  for (const ParameterValue & v : {ParameterValue(true), ParameterValue(int64_t{-7}),
      ParameterValue(1.25), ParameterValue("s"), ParameterValue(std::vector<uint8_t>{1, 2}),
      ParameterValue(std::vector<bool>{true, false}), ParameterValue(std::vector<int64_t>{3}),
      ParameterValue(std::vector<double>{0.5}), ParameterValue(std::vector<std::string>{"q"}),
      ParameterValue()})
  {
    const auto msg = v.to_msg();
    EXPECT_EQ(msg.type, static_cast<uint8_t>(v.type()));
    EXPECT_EQ(ParameterValue::from_msg(msg), v);
  }
}

TEST(ParameterValue, DescriptorChecksTypeRangeAndStep)
{
  ParameterDescriptor d;
  d.name = "rate";
  d.type = ParameterType::kDouble;
  d.floating_point_range = mantis::FloatingPointRange{1.0, 100.0, 0.5};
  EXPECT_EQ(mantis::check_parameter_value(d, ParameterValue(10.5)), "");
  EXPECT_EQ(mantis::check_parameter_value(d, ParameterValue("fast")),
    "parameter 'rate' expects type double, got string ('fast')");
  EXPECT_EQ(mantis::check_parameter_value(d, ParameterValue(250.0)),
    "parameter 'rate' = 250.0 is outside [1.0, 100.0]");
  EXPECT_NE(mantis::check_parameter_value(d, ParameterValue(10.2)).find("k * 0.5"),
    std::string::npos);

  ParameterDescriptor n;
  n.name = "frames";
  n.type = ParameterType::kInteger;
  n.integer_range = mantis::IntegerRange{10, 1000, 10};
  EXPECT_EQ(mantis::check_parameter_value(n, ParameterValue(600)), "");
  EXPECT_NE(mantis::check_parameter_value(n, ParameterValue(605)), "");
  EXPECT_NE(mantis::check_parameter_value(n, ParameterValue(5)), "");
  n.dynamic_typing = true;
  EXPECT_EQ(mantis::check_parameter_value(n, ParameterValue("any")), "");
  const auto msg = d.to_msg();
  ASSERT_EQ(msg.floating_point_range.size(), 1u);
  EXPECT_EQ(msg.floating_point_range[0].to_value, 100.0);
}
