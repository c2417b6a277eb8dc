// DDS Security settings of a participant, from ROS 2's environment variables.
//
// Each variable is read as MANTIS_<NAME>, falling back to ROS_<NAME>:
//   SECURITY_ENABLE=true             turn security on (anything else: off)
//   SECURITY_KEYSTORE=DIR            keystore made by `mantis security create-keystore`
//   SECURITY_ENCLAVE_OVERRIDE=/e     use this enclave instead of the participant's
//   SECURITY_STRATEGY=Enforce|Permissive   (default Permissive, as ROS 2)
//
// The participant's enclave (ParticipantOptions::enclave, also its USER_DATA
// "enclave=...;") selects DIR/enclaves/<enclave>. Both plugins call
// security_for_participant() when creating a participant and turn the files
// into their security plugins' properties.
#pragma once

#include <optional>
#include <string>

namespace mantis::rmw {

enum class SecurityStrategy { enforce, permissive };

struct SecuritySettings {
  bool enabled = false;
  SecurityStrategy strategy = SecurityStrategy::permissive;
  std::string keystore;
  std::string enclave_override;

  /// Reads the variables above. Throws std::invalid_argument naming the
  /// variable for a strategy other than Enforce/Permissive.
  static SecuritySettings from_environment();
};

/// Absolute paths of an enclave's files.
struct SecurityFiles {
  std::string enclave;
  std::string directory;
  std::string identity_ca;     ///< identity_ca.cert.pem
  std::string certificate;     ///< cert.pem
  std::string private_key;     ///< key.pem
  std::string permissions_ca;  ///< permissions_ca.cert.pem
  std::string governance;      ///< governance.p7s
  std::string permissions;     ///< permissions.p7s
};

/// The enclave files to secure a participant with, or nullopt for an
/// unsecured participant: security disabled, or (Permissive) keystore /
/// enclave / file missing, with a warning on stderr naming what is missing.
/// Throws std::runtime_error:
///  - Enforce and something missing (names the variable or file);
///  - either strategy, when present files are unusable: a certificate not
///    yet valid or expired, not signed by the identity CA, a key that does
///    not match it, a governance/permissions document not signed by the
///    permissions CA (names the file and the reason).
std::optional<SecurityFiles> resolve_security(const SecuritySettings& settings, const std::string& enclave);

/// resolve_security(SecuritySettings::from_environment(), enclave).
std::optional<SecurityFiles> security_for_participant(const std::string& enclave);

/// Checks the files as resolve_security does (throws std::runtime_error).
void verify_security_files(const SecurityFiles& files);

}  // namespace mantis::rmw
