// Copyright 2026 Mantis developers. Apache-2.0.
// DeskSurvey's set-up from the world annotations and its parameter checks (the survey run itself
// is a system test in tests/, with the whole pipeline).
#include <gtest/gtest.h>

#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <string>

#include "mantis_inventory/components/desk_survey.hpp"
#include "mantis_runtime/mantis.hpp"

namespace
{

const std::string kWorld = MANTIS_INVENTORY_TEST_WORLD;

std::shared_ptr<mantis::Context> make_context()
{
  ::setenv("ROS_LOCALHOST_ONLY", "1", 1);
  const unsigned domain = 1 + static_cast<unsigned>(::getpid()) % 200;
  ::setenv("ROS_DOMAIN_ID", std::to_string(domain).c_str(), 1);
  mantis::InitOptions o;
  o.domain_id = domain;
  o.localhost_only = true;
  return mantis::Context::make({}, o);
}

mantis::NodeOptions options(const std::shared_ptr<mantis::Context> & ctx,
  std::vector<mantis::Parameter> extra = {})
{
  std::vector<mantis::Parameter> p{{"world", kWorld},
    {"output_dir", (std::filesystem::path(MANTIS_TEST_BINARY_DIR) / "desk_survey_test").string()}};
  p.insert(p.end(), extra.begin(), extra.end());
  return mantis::NodeOptions().context(ctx).parameter_overrides(p);
}

TEST(DeskSurvey, DefaultOfficeIsTheFirstAnnotatedDesksRoom)
{
  auto ctx = make_context();
  mantis_inventory::DeskSurvey survey(options(ctx));
  EXPECT_EQ(survey.report().office, "office00");
  EXPECT_EQ(survey.report().classes, (std::vector<std::string>{"mug", "cup", "stapler"}));
  EXPECT_FALSE(survey.done());
  EXPECT_TRUE(std::filesystem::is_directory(std::filesystem::path(MANTIS_TEST_BINARY_DIR) /
    "desk_survey_test" / "scans"));
}

TEST(DeskSurvey, OfficeWithoutDesksIsRejectedNamingIt)
{
  auto ctx = make_context();
  try {
    mantis_inventory::DeskSurvey survey(options(ctx, {{"office", "corridor"}}));
    FAIL() << "accepted a room without desks";
  } catch (const std::invalid_argument & e) {
    EXPECT_NE(std::string(e.what()).find("'corridor'"), std::string::npos) << e.what();
  }
}

TEST(DeskSurvey, BadParametersAreRejected)
{
  auto ctx = make_context();
  EXPECT_THROW(mantis_inventory::DeskSurvey(options(ctx, {{"class_aliases",
    std::vector<std::string>{"paper_cup"}}})), std::invalid_argument);
  EXPECT_THROW(mantis_inventory::DeskSurvey(options(ctx, {{"max_occlusion", 1.5}})), std::invalid_argument);
  EXPECT_THROW(mantis_inventory::DeskSurvey(options(ctx, {{"world", std::string("/nonexistent.yaml")}})),
    std::invalid_argument);
}

}  // namespace
