#include "mantis_rmw/security.hpp"

#include <openssl/bio.h>
#include <openssl/crypto.h>
#include <openssl/err.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509_vfy.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <memory>
#include <stdexcept>
#include <vector>

#include "openssl_support.hpp"

namespace mantis::rmw {

namespace fs = std::filesystem;

namespace {

// The vendors' security plugins use OpenSSL from their own threads until the
// participant is deleted, and Mantis processes may delete it in static
// destructors at exit. OpenSSL's own exit handler (registered on its first
// initialisation) would free its locks before that, and those threads crash
// (SIGSEGV in CRYPTO_THREAD_read_lock under EVP_CipherInit_ex in
// libdds_security_crypto, seen with secured `mantis component list`). So
// OpenSSL is initialised when this library loads, before any participant,
// without that handler; the OS reclaims its memory at exit.
[[maybe_unused]] const bool kOpenSslInitialised = OPENSSL_init_crypto(OPENSSL_INIT_NO_ATEXIT, nullptr) == 1;

// MANTIS_<name>, else ROS_<name>, else "". `used` gets the variable's name.
std::string security_env(const std::string& name, std::string* used = nullptr) {
  for (const char* prefix : {"MANTIS_", "ROS_"}) {
    const std::string var = prefix + name;
    const char* v = std::getenv(var.c_str());
    if (v != nullptr && *v != '\0') {
      if (used != nullptr) {
        *used = var;
      }
      return v;
    }
  }
  if (used != nullptr) {
    *used = "MANTIS_" + name;
  }
  return {};
}

using openssl::BioPtr;
using openssl::ssl_errors;
using openssl::X509Ptr;

BioPtr open_file(const std::string& path) {
  BioPtr b(BIO_new_file(path.c_str(), "r"));
  if (!b) {
    ERR_clear_error();
    throw std::runtime_error("DDS Security: cannot read '" + path + "'");
  }
  return b;
}

X509Ptr load_cert(const std::string& path) {
  BioPtr b = open_file(path);
  X509Ptr cert(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!cert) {
    throw std::runtime_error("DDS Security: '" + path + "' is not a PEM certificate: " + ssl_errors());
  }
  return cert;
}

std::string asn1_time_text(const ASN1_TIME* t) {
  BioPtr b(BIO_new(BIO_s_mem()));
  ASN1_TIME_print(b.get(), t);
  char* data = nullptr;
  const long n = BIO_get_mem_data(b.get(), &data);
  return std::string(data, static_cast<std::size_t>(n));
}

void check_time(const X509* cert, const std::string& path) {
  const ASN1_TIME* before = X509_get0_notBefore(cert);
  const ASN1_TIME* after = X509_get0_notAfter(cert);
  if (X509_cmp_current_time(before) > 0) {
    throw std::runtime_error("DDS Security: certificate '" + path + "' is not valid before " + asn1_time_text(before));
  }
  if (X509_cmp_current_time(after) < 0) {
    throw std::runtime_error("DDS Security: certificate '" + path + "' expired on " + asn1_time_text(after));
  }
}

void check_signed_by(X509* cert, const std::string& cert_path, X509* ca, const std::string& ca_path) {
  EVP_PKEY* ca_key = X509_get0_pubkey(ca);
  if (ca_key == nullptr || X509_verify(cert, ca_key) != 1) {
    ERR_clear_error();
    throw std::runtime_error("DDS Security: certificate '" + cert_path + "' is not signed by the identity CA '" +
                             ca_path + "'");
  }
}

void check_document(const std::string& p7s, X509* permissions_ca, const std::string& ca_path) {
  BioPtr b = open_file(p7s);
  BIO* content = nullptr;
  openssl::Pkcs7Ptr p7(SMIME_read_PKCS7(b.get(), &content));
  BioPtr content_owner(content);
  if (!p7) {
    throw std::runtime_error("DDS Security: '" + p7s + "' is not an S/MIME signed document: " + ssl_errors());
  }
  openssl::StorePtr store(X509_STORE_new());
  X509_STORE_add_cert(store.get(), permissions_ca);
  BioPtr out(BIO_new(BIO_s_mem()));
  if (PKCS7_verify(p7.get(), nullptr, store.get(), content, out.get(), PKCS7_TEXT) != 1) {
    throw std::runtime_error("DDS Security: '" + p7s + "' is not signed by the permissions CA '" + ca_path +
                             "': " + ssl_errors());
  }
}

}  // namespace

SecuritySettings SecuritySettings::from_environment() {
  SecuritySettings s;
  s.enabled = security_env("SECURITY_ENABLE") == "true";
  s.keystore = security_env("SECURITY_KEYSTORE");
  s.enclave_override = security_env("SECURITY_ENCLAVE_OVERRIDE");
  std::string var;
  const std::string strategy = security_env("SECURITY_STRATEGY", &var);
  if (strategy.empty() || strategy == "Permissive") {
    s.strategy = SecurityStrategy::permissive;
  } else if (strategy == "Enforce") {
    s.strategy = SecurityStrategy::enforce;
  } else {
    throw std::invalid_argument(var + "='" + strategy + "': expected Enforce or Permissive");
  }
  return s;
}

std::optional<SecurityFiles> resolve_security(const SecuritySettings& settings, const std::string& enclave) {
  if (!settings.enabled) {
    return std::nullopt;
  }
  const bool enforce = settings.strategy == SecurityStrategy::enforce;
  auto missing = [&](const std::string& what) -> std::optional<SecurityFiles> {
    if (enforce) {
      throw std::runtime_error("DDS Security (strategy Enforce): " + what);
    }
    std::fprintf(stderr, "mantis_rmw: warning: DDS Security (strategy Permissive): %s; running UNSECURED\n",
                 what.c_str());
    return std::nullopt;
  };
  if (settings.keystore.empty()) {
    return missing("security is enabled but no keystore is set (MANTIS_SECURITY_KEYSTORE or ROS_SECURITY_KEYSTORE)");
  }
  SecurityFiles f;
  f.enclave = settings.enclave_override.empty() ? enclave : settings.enclave_override;
  if (f.enclave.empty() || f.enclave[0] != '/') {
    throw std::runtime_error("DDS Security: enclave '" + f.enclave + "' is not an absolute name like /robot/node");
  }
  const fs::path keystore = fs::absolute(settings.keystore);
  if (!fs::is_directory(keystore)) {
    return missing("keystore '" + keystore.string() + "' is not a directory");
  }
  const fs::path dir = keystore / "enclaves" / f.enclave.substr(1);
  if (!fs::is_directory(dir)) {
    return missing("enclave '" + f.enclave + "' has no directory '" + dir.string() + "' in the keystore");
  }
  f.directory = dir.string();
  f.identity_ca = (dir / "identity_ca.cert.pem").string();
  f.certificate = (dir / "cert.pem").string();
  f.private_key = (dir / "key.pem").string();
  f.permissions_ca = (dir / "permissions_ca.cert.pem").string();
  f.governance = (dir / "governance.p7s").string();
  f.permissions = (dir / "permissions.p7s").string();
  for (const std::string* p : {&f.identity_ca, &f.certificate, &f.private_key, &f.permissions_ca, &f.governance,
                               &f.permissions}) {
    if (!fs::is_regular_file(*p)) {
      return missing("enclave '" + f.enclave + "' lacks the file '" + *p + "'");
    }
  }
  verify_security_files(f);
  return f;
}

std::optional<SecurityFiles> security_for_participant(const std::string& enclave) {
  return resolve_security(SecuritySettings::from_environment(), enclave);
}

void verify_security_files(const SecurityFiles& f) {
  X509Ptr ca = load_cert(f.identity_ca);
  X509Ptr cert = load_cert(f.certificate);
  X509Ptr perm_ca = load_cert(f.permissions_ca);
  check_time(ca.get(), f.identity_ca);
  check_time(perm_ca.get(), f.permissions_ca);
  check_time(cert.get(), f.certificate);
  check_signed_by(cert.get(), f.certificate, ca.get(), f.identity_ca);
  BioPtr kb = open_file(f.private_key);
  openssl::KeyPtr key(PEM_read_bio_PrivateKey(kb.get(), nullptr, nullptr, nullptr));
  if (!key) {
    throw std::runtime_error("DDS Security: '" + f.private_key + "' is not an unencrypted PEM private key: " +
                             ssl_errors());
  }
  if (X509_check_private_key(cert.get(), key.get()) != 1) {
    ERR_clear_error();
    throw std::runtime_error("DDS Security: private key '" + f.private_key + "' does not belong to certificate '" +
                             f.certificate + "'");
  }
  check_document(f.governance, perm_ca.get(), f.permissions_ca);
  check_document(f.permissions, perm_ca.get(), f.permissions_ca);
}

}  // namespace mantis::rmw
