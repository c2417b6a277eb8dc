#include <gtest/gtest.h>

#include <cstdlib>
#include <functional>
#include <stdexcept>
#include <string>

#include "mantis_rmw/loader.hpp"

namespace mantis::rmw {
namespace {

std::string error_of(const std::function<void()>& f) {
  try {
    f();
  } catch (const std::exception& e) {
    return e.what();
  }
  return {};
}

// Order matters: the first successful load fixes this process's middleware.
TEST(Loader, UnknownImplementationListsWhatWasSearched) {
  const std::string msg = error_of([] { load_middleware("nosuchdds"); });
  EXPECT_NE(msg.find("cannot load middleware implementation 'nosuchdds'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("libmantis_rmw_nosuchdds.so"), std::string::npos) << msg;
  EXPECT_NE(msg.find("Searched:"), std::string::npos) << msg;
  EXPECT_NE(msg.find("dynamic loader"), std::string::npos) << msg;
  // Sorted; fastdds is there when the package was built with MANTIS_RMW_BUILD_FASTDDS.
  EXPECT_NE(msg.find("Implementations found next to libmantis_rmw.so: cyclonedds"), std::string::npos) << msg;
}

TEST(Loader, RejectsNamesThatAreNotIdentifiers) {
  const std::string msg = error_of([] { load_middleware("../evil"); });
  EXPECT_NE(msg.find("invalid middleware implementation name '../evil'"), std::string::npos) << msg;
}

TEST(Loader, DefaultIsCycloneDdsAndLoadsOncePerProcess) {
  unsetenv("MANTIS_RMW_IMPLEMENTATION");
  EXPECT_EQ(implementation_from_environment(), "cyclonedds");
  Middleware& mw = load_middleware();
  EXPECT_EQ(mw.name(), "cyclonedds");
  EXPECT_EQ(&load_middleware("cyclonedds"), &mw);
  const std::string msg = error_of([] { load_middleware("fastdds"); });
  EXPECT_NE(msg.find("already loaded"), std::string::npos) << msg;
}

TEST(Loader, EnvironmentSelectsImplementation) {
  setenv("MANTIS_RMW_IMPLEMENTATION", "fastdds", 1);
  EXPECT_EQ(implementation_from_environment(), "fastdds");
  unsetenv("MANTIS_RMW_IMPLEMENTATION");
}

TEST(Environment, DomainIdDefaultsToZeroAndIsValidated) {
  unsetenv("ROS_DOMAIN_ID");
  EXPECT_EQ(domain_id_from_environment(), 0u);
  setenv("ROS_DOMAIN_ID", "42", 1);
  EXPECT_EQ(domain_id_from_environment(), 42u);
  setenv("ROS_DOMAIN_ID", "233", 1);
  EXPECT_NE(error_of([] { domain_id_from_environment(); }).find("ROS_DOMAIN_ID='233'"), std::string::npos);
  setenv("ROS_DOMAIN_ID", "-1", 1);
  EXPECT_THROW(domain_id_from_environment(), std::invalid_argument);
  setenv("ROS_DOMAIN_ID", "7x", 1);
  EXPECT_THROW(domain_id_from_environment(), std::invalid_argument);
  unsetenv("ROS_DOMAIN_ID");
}

TEST(Environment, LocalhostOnlyFromRosVariables) {
  unsetenv("ROS_LOCALHOST_ONLY");
  unsetenv("ROS_AUTOMATIC_DISCOVERY_RANGE");
  EXPECT_FALSE(localhost_only_from_environment());
  setenv("ROS_LOCALHOST_ONLY", "1", 1);
  EXPECT_TRUE(ParticipantOptions::from_environment().localhost_only);
  unsetenv("ROS_LOCALHOST_ONLY");
  setenv("ROS_AUTOMATIC_DISCOVERY_RANGE", "LOCALHOST", 1);
  EXPECT_TRUE(localhost_only_from_environment());
  unsetenv("ROS_AUTOMATIC_DISCOVERY_RANGE");
}

}  // namespace
}  // namespace mantis::rmw
