// mantis-security: DDS Security keystores in the SROS2 layout (`mantis security ...`).
#include <CLI/CLI.hpp>
#include <cstdio>
#include <exception>
#include <filesystem>
#include <string>

#include "mantis_rmw/keystore.hpp"

namespace ks = mantis::rmw::keystore;

int main(int argc, char** argv) {
  CLI::App app{
      "DDS Security keystores (SROS2 layout) for Mantis.\n"
      "Use a keystore with MANTIS_SECURITY_ENABLE=true MANTIS_SECURITY_KEYSTORE=DIR\n"
      "[MANTIS_SECURITY_STRATEGY=Enforce] [MANTIS_SECURITY_ENCLAVE_OVERRIDE=/enclave]\n"
      "(ROS_SECURITY_* work too). See src/mantis_rmw/SECURITY.md.",
      "mantis-security"};
  app.require_subcommand(1);

  std::string dir;
  std::string enclave;
  std::string policy;
  double days = 3650.0;
  double start_days = 0.0;

  auto* keystore = app.add_subcommand("create-keystore",
                                      "Create DIR with an identity CA, a permissions CA (self-signed, EC P-256) and "
                                      "the signed governance document");
  keystore->add_option("DIR", dir, "keystore directory (created)")->required();
  keystore->add_option("--days", days, "CA certificate validity in days")->capture_default_str();

  auto* create_enclave = app.add_subcommand(
      "create-enclave",
      "Create DIR/enclaves/<ENCLAVE>: a key, a certificate signed by the identity CA (subject CN=<ENCLAVE>) and "
      "permissions allowing every topic, signed by the permissions CA");
  create_enclave->add_option("DIR", dir, "keystore directory")->required();
  create_enclave->add_option("ENCLAVE", enclave, "absolute enclave name, e.g. /robot/detector")->required();
  create_enclave->add_option("--days", days, "certificate validity in days")->capture_default_str();
  create_enclave->add_option("--start-offset-days", start_days,
                             "certificate notBefore relative to now in days (negative: in the past; "
                             "with --days makes expired certificates for tests)")
      ->capture_default_str();

  auto* create_permission = app.add_subcommand(
      "create-permission",
      "Replace the permissions of ENCLAVE with the topics and services POLICY (SROS2 policy XML subset) grants it");
  create_permission->add_option("DIR", dir, "keystore directory")->required();
  create_permission->add_option("ENCLAVE", enclave, "absolute enclave name")->required();
  create_permission->add_option("POLICY", policy, "SROS2 policy file (<policy><enclaves><enclave path=...>)")
      ->required()
      ->check(CLI::ExistingFile);

  std::string other;
  auto* handshake_order = app.add_subcommand(
      "handshake-order",
      "Print which of two enclaves begins the DDS Security authentication handshake (the one whose identity "
      "gives the lower adjusted GUID). Mixed Cyclone DDS 0.10 / Fast DDS 2.9 systems authenticate only when the "
      "Cyclone participant begins it (see SECURITY.md)");
  handshake_order->add_option("DIR", dir, "keystore directory")->required();
  handshake_order->add_option("ENCLAVE", enclave, "absolute enclave name")->required();
  handshake_order->add_option("OTHER", other, "absolute enclave name")->required();

  CLI11_PARSE(app, argc, argv);
  try {
    ks::Validity validity;
    validity.duration_s = static_cast<std::int64_t>(days * 86400.0);
    validity.start_offset_s = static_cast<std::int64_t>(start_days * 86400.0);
    if (keystore->parsed()) {
      std::fprintf(stderr, "creating keystore %s ...\n", dir.c_str());
      ks::create_keystore(dir, validity);
      std::printf("%s\n", std::filesystem::absolute(dir).c_str());
    } else if (create_enclave->parsed()) {
      ks::create_enclave(dir, enclave, validity);
      std::printf("%s\n", std::filesystem::absolute(ks::enclave_directory(dir, enclave)).c_str());
    } else if (create_permission->parsed()) {
      ks::create_permission(dir, enclave, policy);
      std::printf("%s\n", (std::filesystem::absolute(ks::enclave_directory(dir, enclave)) / "permissions.xml").c_str());
    } else if (handshake_order->parsed()) {
      ks::validate_enclave_name(enclave);
      ks::validate_enclave_name(other);
      const int order = ks::begins_handshake(ks::enclave_directory(dir, enclave) / "cert.pem",
                                             ks::enclave_directory(dir, other) / "cert.pem");
      if (order == 0) {
        std::printf("either (same certificate subject: decided at random per participant)\n");
      } else {
        std::printf("%s\n", (order > 0 ? enclave : other).c_str());
      }
    }
  } catch (const std::exception& e) {
    std::fprintf(stderr, "mantis-security: error: %s\n", e.what());
    return 1;
  }
  return 0;
}
