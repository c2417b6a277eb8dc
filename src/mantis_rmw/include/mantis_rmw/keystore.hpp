// DDS Security keystore in the SROS2 layout (library of `mantis security`).
//
//   DIR/public/identity_ca.cert.pem      identity CA (self-signed, EC P-256)
//   DIR/public/permissions_ca.cert.pem   permissions CA (self-signed, EC P-256)
//   DIR/public/ca.cert.pem               -> identity_ca.cert.pem (SROS2 name)
//   DIR/private/{identity_ca,permissions_ca}.key.pem, ca.key.pem -> identity_ca.key.pem
//   DIR/enclaves/governance.xml, governance.p7s (signed by the permissions CA)
//   DIR/enclaves/<enclave>/cert.pem, key.pem        identity, signed by the identity CA
//   DIR/enclaves/<enclave>/identity_ca.cert.pem, permissions_ca.cert.pem, governance.p7s
//   DIR/enclaves/<enclave>/permissions.xml, permissions.p7s (signed by the permissions CA)
//
// Signed documents are S/MIME clear-signed as SROS2 does (PKCS#7 signedData,
// SHA-256, multipart/signed with the document as a text/plain part and a
// detached signature part), which both Cyclone DDS's and Fast DDS's
// access-control plugins verify, also when sent by the other vendor. Everything throws std::invalid_argument
// (bad argument, naming it) or std::runtime_error (file or OpenSSL failure,
// naming the file).
#pragma once

#include <array>
#include <cstdint>
#include <filesystem>
#include <string>
#include <vector>

namespace mantis::rmw::keystore {

/// Certificate validity relative to now.
struct Validity {
  /// Seconds from now to notBefore (negative: in the past).
  std::int64_t start_offset_s = 0;
  /// Seconds from notBefore to notAfter (> 0). Default 10 years.
  std::int64_t duration_s = 10LL * 365 * 24 * 3600;
  void validate() const;
};

/// DDS topic patterns (fnmatch, as the DDS Security spec) an enclave may use.
struct TopicGrants {
  std::vector<std::string> publish;
  std::vector<std::string> subscribe;
  std::vector<std::string> deny_publish;
  std::vector<std::string> deny_subscribe;
};

/// Checks an enclave name: absolute ("/a/b"), segments of [A-Za-z0-9_],
/// not "/" alone. Throws std::invalid_argument naming it.
void validate_enclave_name(const std::string& enclave);

/// Directory of an enclave: DIR/enclaves/<enclave without leading '/'>.
std::filesystem::path enclave_directory(const std::filesystem::path& keystore, const std::string& enclave);

/// Creates the keystore. Refuses (std::runtime_error) when DIR already holds
/// one (DIR/public/identity_ca.cert.pem exists).
void create_keystore(const std::filesystem::path& dir, const Validity& validity = {});

/// Creates an enclave with an identity certificate (subject "CN=<enclave>")
/// and permissions allowing every topic. Refuses when it already exists.
void create_enclave(const std::filesystem::path& dir, const std::string& enclave, const Validity& validity = {});

/// Replaces the enclave's permissions with the grants for `enclave` in the
/// SROS2 policy file (see topic_grants_from_policy).
void create_permission(const std::filesystem::path& dir, const std::string& enclave,
                       const std::filesystem::path& policy_file);

/// Parses an SROS2 policy document (subset: <policy><enclaves><enclave
/// path=...><profiles><profile ns=... node=...> with <topics publish|subscribe
/// ="ALLOW|DENY"><topic>name</topic></topics> and <services request|reply=
/// "ALLOW|DENY"><service>name</service></services>) and returns the DDS
/// topic patterns of `enclave`: topic "t" in namespace "/ns" -> "rt/ns/t",
/// service "s" -> "rq/ns/sRequest" + "rr/ns/sReply". Every enclave may also
/// publish and subscribe "ros_discovery_info". `source` names the document in
/// errors. Throws std::invalid_argument for a malformed document or when the
/// enclave is not in it.
TopicGrants topic_grants_from_policy(const std::string& policy_xml, const std::string& enclave,
                                     const std::string& source);

/// The governance document written by create_keystore: domains 0..230 (Cyclone accepts no higher id in security documents),
/// unauthenticated participants refused, join/read/write access control on,
/// discovery, liveliness and data ENCRYPT, RTPS messages SIGN.
std::string governance_xml();

/// A permissions document with one grant for `subject` (e.g. "CN=/talker").
std::string permissions_xml(const std::string& grant_name, const std::string& subject, const TopicGrants& grants,
                            const Validity& validity);

/// The first 6 bytes of the participant GUID prefix that DDS Security derives
/// from an identity certificate (DDS Security 1.1, 9.3.3: a set first bit, then
/// the first 47 bits of SHA-256 over the DER subject name). Both Cyclone DDS and
/// Fast DDS let the participant whose GUID compares lower begin the
/// authentication handshake, so for two different subjects this decides which
/// side sends the handshake request. Throws std::runtime_error naming the file.
std::array<std::uint8_t, 6> adjusted_guid_head(const std::filesystem::path& cert_pem);

/// Whether a participant with identity `cert_pem` begins the handshake with one
/// holding `peer_cert_pem`: +1 yes, -1 the peer does, 0 undecided by the
/// certificates (same subject: the rest of the GUIDs decides, at random).
int begins_handshake(const std::filesystem::path& cert_pem, const std::filesystem::path& peer_cert_pem);

/// S/MIME-signs `document` with the certificate and key (PEM files).
std::string smime_sign(const std::string& document, const std::filesystem::path& cert_pem,
                       const std::filesystem::path& key_pem);

}  // namespace mantis::rmw::keystore
