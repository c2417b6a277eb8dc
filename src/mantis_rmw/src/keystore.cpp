#include "mantis_rmw/keystore.hpp"

#include <openssl/bio.h>
#include <openssl/bn.h>
#include <openssl/err.h>
#include <openssl/evp.h>
#include <openssl/pem.h>
#include <openssl/pkcs7.h>
#include <openssl/x509.h>
#include <openssl/x509v3.h>
#include <sys/stat.h>
#include <tinyxml2.h>

#include <chrono>
#include <ctime>
#include <fstream>
#include <memory>
#include <sstream>
#include <stdexcept>

#include "openssl_support.hpp"

namespace mantis::rmw::keystore {

namespace fs = std::filesystem;

namespace {

using openssl::BioPtr;
using openssl::KeyPtr;
using openssl::Pkcs7Ptr;
using openssl::X509Ptr;

[[noreturn]] void fail(const std::string& what) {
  const std::string errors = openssl::ssl_errors();
  throw std::runtime_error(what + ": " + (errors.empty() ? "no OpenSSL error reported" : errors));
}

std::string read_file(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  if (!in) {
    throw std::runtime_error("cannot read '" + p.string() + "'");
  }
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

void write_file(const fs::path& p, const std::string& content, bool secret = false) {
  {
    std::ofstream out(p, std::ios::binary | std::ios::trunc);
    if (!out) {
      throw std::runtime_error("cannot write '" + p.string() + "'");
    }
    out << content;
    if (!out) {
      throw std::runtime_error("cannot write '" + p.string() + "'");
    }
  }
  if (secret && ::chmod(p.c_str(), 0600) != 0) {
    throw std::runtime_error("cannot restrict permissions of '" + p.string() + "'");
  }
}

std::string bio_text(BIO* b) {
  char* data = nullptr;
  const long n = BIO_get_mem_data(b, &data);
  return std::string(data, static_cast<std::size_t>(n));
}

KeyPtr generate_key() {
  KeyPtr key(EVP_EC_gen("P-256"));
  if (!key) {
    fail("generating an EC P-256 key");
  }
  return key;
}

KeyPtr load_key(const fs::path& p) {
  const std::string pem = read_file(p);
  BioPtr b(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  KeyPtr key(PEM_read_bio_PrivateKey(b.get(), nullptr, nullptr, nullptr));
  if (!key) {
    fail("'" + p.string() + "' is not a PEM private key");
  }
  return key;
}

X509Ptr load_cert(const fs::path& p) {
  const std::string pem = read_file(p);
  BioPtr b(BIO_new_mem_buf(pem.data(), static_cast<int>(pem.size())));
  X509Ptr cert(PEM_read_bio_X509(b.get(), nullptr, nullptr, nullptr));
  if (!cert) {
    fail("'" + p.string() + "' is not a PEM certificate");
  }
  return cert;
}

std::string key_pem(EVP_PKEY* key) {
  BioPtr b(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_PrivateKey(b.get(), key, nullptr, nullptr, 0, nullptr, nullptr) != 1) {
    fail("encoding a private key");
  }
  return bio_text(b.get());
}

std::string cert_pem(X509* cert) {
  BioPtr b(BIO_new(BIO_s_mem()));
  if (PEM_write_bio_X509(b.get(), cert) != 1) {
    fail("encoding a certificate");
  }
  return bio_text(b.get());
}

void add_extension(X509* cert, X509* issuer, int nid, const char* value) {
  X509V3_CTX ctx;
  X509V3_set_ctx_nodb(&ctx);
  X509V3_set_ctx(&ctx, issuer, cert, nullptr, nullptr, 0);
  X509_EXTENSION* ext = X509V3_EXT_conf_nid(nullptr, &ctx, nid, value);
  if (ext == nullptr) {
    fail(std::string("creating certificate extension ") + OBJ_nid2sn(nid));
  }
  const int ok = X509_add_ext(cert, ext, -1);
  X509_EXTENSION_free(ext);
  if (ok != 1) {
    fail(std::string("adding certificate extension ") + OBJ_nid2sn(nid));
  }
}

// A certificate for `subject_cn` with `key`'s public key, signed by
// issuer_key; self-signed when issuer is null.
X509Ptr make_certificate(const std::string& subject_cn, EVP_PKEY* key, X509* issuer, EVP_PKEY* issuer_key,
                         bool is_ca, const Validity& validity) {
  X509Ptr cert(X509_new());
  if (!cert || X509_set_version(cert.get(), 2) != 1) {
    fail("creating a certificate");
  }
  // Random positive 63-bit serial number.
  BIGNUM* bn = BN_new();
  if (bn == nullptr || BN_rand(bn, 63, BN_RAND_TOP_ANY, BN_RAND_BOTTOM_ANY) != 1 ||
      BN_to_ASN1_INTEGER(bn, X509_get_serialNumber(cert.get())) == nullptr) {
    BN_free(bn);
    fail("creating a serial number");
  }
  BN_free(bn);
  if (X509_gmtime_adj(X509_getm_notBefore(cert.get()), static_cast<long>(validity.start_offset_s)) == nullptr ||
      X509_gmtime_adj(X509_getm_notAfter(cert.get()),
                      static_cast<long>(validity.start_offset_s + validity.duration_s)) == nullptr) {
    fail("setting the certificate validity");
  }
  X509_NAME* name = X509_get_subject_name(cert.get());
  if (X509_NAME_add_entry_by_txt(name, "CN", MBSTRING_UTF8,
                                 reinterpret_cast<const unsigned char*>(subject_cn.c_str()), -1, -1, 0) != 1) {
    fail("setting the certificate subject CN=" + subject_cn);
  }
  X509* issuer_cert = issuer != nullptr ? issuer : cert.get();
  if (X509_set_issuer_name(cert.get(), X509_get_subject_name(issuer_cert)) != 1 ||
      X509_set_pubkey(cert.get(), key) != 1) {
    fail("setting the certificate issuer and key");
  }
  add_extension(cert.get(), issuer_cert, NID_basic_constraints, is_ca ? "critical,CA:TRUE" : "critical,CA:FALSE");
  add_extension(cert.get(), issuer_cert, NID_key_usage,
                is_ca ? "critical,keyCertSign,cRLSign,digitalSignature" : "critical,digitalSignature,keyAgreement");
  add_extension(cert.get(), issuer_cert, NID_subject_key_identifier, "hash");
  if (X509_sign(cert.get(), issuer_key != nullptr ? issuer_key : key, EVP_sha256()) == 0) {
    fail("signing the certificate for CN=" + subject_cn);
  }
  return cert;
}

std::string iso_time(std::int64_t offset_s) {
  const std::time_t t = std::time(nullptr) + static_cast<std::time_t>(offset_s);
  std::tm tm{};
  gmtime_r(&t, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y-%m-%dT%H:%M:%S", &tm);
  return buf;
}

std::string xml_escape(const std::string& s) {
  std::string out;
  for (char c : s) {
    switch (c) {
      case '<': out += "&lt;"; break;
      case '>': out += "&gt;"; break;
      case '&': out += "&amp;"; break;
      case '"': out += "&quot;"; break;
      default: out += c;
    }
  }
  return out;
}

std::string topics_element(const char* tag, const std::vector<std::string>& topics) {
  if (topics.empty()) {
    return {};
  }
  std::string out = std::string("      <") + tag + "><topics>\n";
  for (const auto& t : topics) {
    out += "        <topic>" + xml_escape(t) + "</topic>\n";
  }
  out += std::string("      </topics></") + tag + ">\n";
  return out;
}

const char* kDomains = "      <domains><id_range><min>0</min><max>230</max></id_range></domains>\n";

void sign_to(const fs::path& out, const fs::path& doc, const fs::path& cert, const fs::path& key) {
  write_file(out, smime_sign(read_file(doc), cert, key));
}

std::string subject_of(const fs::path& cert_file) {
  X509Ptr cert = load_cert(cert_file);
  X509_NAME* name = X509_get_subject_name(cert.get());
  const int idx = X509_NAME_get_index_by_NID(name, NID_commonName, -1);
  if (idx < 0) {
    throw std::runtime_error("certificate '" + cert_file.string() + "' has no CN in its subject");
  }
  const ASN1_STRING* cn = X509_NAME_ENTRY_get_data(X509_NAME_get_entry(name, idx));
  return "CN=" + std::string(reinterpret_cast<const char*>(ASN1_STRING_get0_data(cn)),
                             static_cast<std::size_t>(ASN1_STRING_length(cn)));
}

void write_permissions(const fs::path& dir, const std::string& enclave, const TopicGrants& grants) {
  const fs::path edir = enclave_directory(dir, enclave);
  const fs::path cert = edir / "cert.pem";
  if (!fs::exists(cert)) {
    throw std::runtime_error("enclave '" + enclave + "' does not exist in keystore '" + dir.string() +
                             "' (no " + cert.string() + "); run create-enclave first");
  }
  const std::string xml = permissions_xml(enclave, subject_of(cert), grants, Validity{});
  write_file(edir / "permissions.xml", xml);
  sign_to(edir / "permissions.p7s", edir / "permissions.xml", dir / "public" / "permissions_ca.cert.pem",
          dir / "private" / "permissions_ca.key.pem");
}

void make_ca(const fs::path& dir, const std::string& name, const std::string& cn, const Validity& validity) {
  KeyPtr key = generate_key();
  X509Ptr cert = make_certificate(cn, key.get(), nullptr, nullptr, true, validity);
  write_file(dir / "private" / (name + ".key.pem"), key_pem(key.get()), true);
  write_file(dir / "public" / (name + ".cert.pem"), cert_pem(cert.get()));
}

// "ns" + "name" as a fully qualified ROS name; rejects private names.
std::string qualify(const std::string& ns, const std::string& name, const std::string& source) {
  if (name.empty()) {
    throw std::invalid_argument(source + ": empty topic or service name");
  }
  if (name[0] == '~') {
    throw std::invalid_argument(source + ": private name '" + name + "' is not supported; use an absolute name");
  }
  if (name[0] == '/') {
    return name;
  }
  std::string n = ns.empty() ? "/" : ns;
  if (n[0] != '/') {
    n = "/" + n;
  }
  if (n.back() != '/') {
    n += '/';
  }
  return n + name;
}

}  // namespace

void Validity::validate() const {
  if (duration_s <= 0) {
    throw std::invalid_argument("certificate validity: duration must be > 0 s, got " + std::to_string(duration_s));
  }
}

void validate_enclave_name(const std::string& enclave) {
  if (enclave.size() < 2 || enclave[0] != '/' || enclave.back() == '/') {
    throw std::invalid_argument("enclave '" + enclave + "': expected an absolute name like /robot/detector");
  }
  char prev = 0;
  for (char c : enclave) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') || c == '_' ||
                    (c == '/' && prev != '/');
    if (!ok) {
      throw std::invalid_argument("enclave '" + enclave + "': only letters, digits, '_' and single '/' allowed");
    }
    prev = c;
  }
}

fs::path enclave_directory(const fs::path& keystore, const std::string& enclave) {
  return keystore / "enclaves" / enclave.substr(enclave.find_first_not_of('/') == std::string::npos
                                                    ? enclave.size()
                                                    : enclave.find_first_not_of('/'));
}

void create_keystore(const fs::path& dir, const Validity& validity) {
  validity.validate();
  if (fs::exists(dir / "public" / "identity_ca.cert.pem")) {
    throw std::runtime_error("'" + dir.string() + "' already holds a keystore (public/identity_ca.cert.pem exists)");
  }
  fs::create_directories(dir / "public");
  fs::create_directories(dir / "private");
  fs::create_directories(dir / "enclaves");
  ::chmod((dir / "private").c_str(), 0700);
  make_ca(dir, "identity_ca", "mantis identity CA", validity);
  make_ca(dir, "permissions_ca", "mantis permissions CA", validity);
  for (const char* sub : {"public", "private"}) {
    const std::string ext = std::string(sub) == "public" ? ".cert.pem" : ".key.pem";
    const fs::path link = dir / sub / ("ca" + ext);
    fs::remove(link);
    fs::create_symlink("identity_ca" + ext, link);
  }
  write_file(dir / "enclaves" / "governance.xml", governance_xml());
  sign_to(dir / "enclaves" / "governance.p7s", dir / "enclaves" / "governance.xml",
          dir / "public" / "permissions_ca.cert.pem", dir / "private" / "permissions_ca.key.pem");
}

void create_enclave(const fs::path& dir, const std::string& enclave, const Validity& validity) {
  validate_enclave_name(enclave);
  validity.validate();
  const fs::path ca_cert = dir / "public" / "identity_ca.cert.pem";
  if (!fs::exists(ca_cert)) {
    throw std::runtime_error("'" + dir.string() + "' is not a keystore (no " + ca_cert.string() +
                             "); run create-keystore first");
  }
  const fs::path edir = enclave_directory(dir, enclave);
  if (fs::exists(edir / "cert.pem")) {
    throw std::runtime_error("enclave '" + enclave + "' already exists (" + (edir / "cert.pem").string() + ")");
  }
  fs::create_directories(edir);
  X509Ptr ca = load_cert(ca_cert);
  KeyPtr ca_key = load_key(dir / "private" / "identity_ca.key.pem");
  KeyPtr key = generate_key();
  X509Ptr cert = make_certificate(enclave, key.get(), ca.get(), ca_key.get(), false, validity);
  write_file(edir / "key.pem", key_pem(key.get()), true);
  write_file(edir / "cert.pem", cert_pem(cert.get()));
  for (const char* f : {"identity_ca.cert.pem", "permissions_ca.cert.pem"}) {
    fs::copy_file(dir / "public" / f, edir / f, fs::copy_options::overwrite_existing);
  }
  fs::copy_file(dir / "enclaves" / "governance.p7s", edir / "governance.p7s", fs::copy_options::overwrite_existing);
  TopicGrants all;
  all.publish = {"*"};
  all.subscribe = {"*"};
  write_permissions(dir, enclave, all);
}

void create_permission(const fs::path& dir, const std::string& enclave, const fs::path& policy_file) {
  validate_enclave_name(enclave);
  const TopicGrants grants = topic_grants_from_policy(read_file(policy_file), enclave, policy_file.string());
  write_permissions(dir, enclave, grants);
}

TopicGrants topic_grants_from_policy(const std::string& policy_xml, const std::string& enclave,
                                     const std::string& source) {
  tinyxml2::XMLDocument doc;
  if (doc.Parse(policy_xml.c_str(), policy_xml.size()) != tinyxml2::XML_SUCCESS) {
    throw std::invalid_argument(source + ": not well-formed XML: " + std::string(doc.ErrorStr()));
  }
  const tinyxml2::XMLElement* policy = doc.FirstChildElement("policy");
  const tinyxml2::XMLElement* enclaves = policy != nullptr ? policy->FirstChildElement("enclaves") : nullptr;
  if (enclaves == nullptr) {
    throw std::invalid_argument(source + ": expected <policy><enclaves>...");
  }
  const tinyxml2::XMLElement* found = nullptr;
  std::string listed;
  for (auto* e = enclaves->FirstChildElement("enclave"); e != nullptr; e = e->NextSiblingElement("enclave")) {
    const char* path = e->Attribute("path");
    listed += std::string(listed.empty() ? "" : ", ") + (path != nullptr ? path : "(no path)");
    if (path != nullptr && enclave == path) {
      found = e;
    }
  }
  if (found == nullptr) {
    throw std::invalid_argument(source + ": no <enclave path=\"" + enclave + "\"> (enclaves: " +
                                (listed.empty() ? "none" : listed) + ")");
  }
  TopicGrants g;
  auto add = [&](const char* value, const std::string& dds, std::vector<std::string>& allow,
                 std::vector<std::string>& deny, const std::string& where) {
    const std::string v = value;
    if (v == "ALLOW") {
      allow.push_back(dds);
    } else if (v == "DENY") {
      deny.push_back(dds);
    } else {
      throw std::invalid_argument(source + ": " + where + ": expected ALLOW or DENY, got '" + v + "'");
    }
  };
  const tinyxml2::XMLElement* profiles = found->FirstChildElement("profiles");
  if (profiles == nullptr) {
    throw std::invalid_argument(source + ": enclave " + enclave + " has no <profiles>");
  }
  for (auto* p = profiles->FirstChildElement("profile"); p != nullptr; p = p->NextSiblingElement("profile")) {
    const std::string ns = p->Attribute("ns") != nullptr ? p->Attribute("ns") : "/";
    for (auto* t = p->FirstChildElement("topics"); t != nullptr; t = t->NextSiblingElement("topics")) {
      for (auto* n = t->FirstChildElement("topic"); n != nullptr; n = n->NextSiblingElement("topic")) {
        const std::string dds = "rt" + qualify(ns, n->GetText() != nullptr ? n->GetText() : "", source);
        if (const char* v = t->Attribute("publish")) {
          add(v, dds, g.publish, g.deny_publish, "topics publish");
        }
        if (const char* v = t->Attribute("subscribe")) {
          add(v, dds, g.subscribe, g.deny_subscribe, "topics subscribe");
        }
      }
    }
    for (auto* s = p->FirstChildElement("services"); s != nullptr; s = s->NextSiblingElement("services")) {
      for (auto* n = s->FirstChildElement("service"); n != nullptr; n = n->NextSiblingElement("service")) {
        const std::string fq = qualify(ns, n->GetText() != nullptr ? n->GetText() : "", source);
        if (const char* v = s->Attribute("request")) {  // client: writes requests, reads replies
          add(v, "rq" + fq + "Request", g.publish, g.deny_publish, "services request");
          add(v, "rr" + fq + "Reply", g.subscribe, g.deny_subscribe, "services request");
        }
        if (const char* v = s->Attribute("reply")) {  // server: reads requests, writes replies
          add(v, "rq" + fq + "Request", g.subscribe, g.deny_subscribe, "services reply");
          add(v, "rr" + fq + "Reply", g.publish, g.deny_publish, "services reply");
        }
      }
    }
  }
  g.publish.push_back("ros_discovery_info");
  g.subscribe.push_back("ros_discovery_info");
  return g;
}

std::string governance_xml() {
  return R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_governance.xsd">
  <domain_access_rules>
    <domain_rule>
      <domains><id_range><min>0</min><max>230</max></id_range></domains>
      <allow_unauthenticated_participants>false</allow_unauthenticated_participants>
      <enable_join_access_control>true</enable_join_access_control>
      <discovery_protection_kind>ENCRYPT</discovery_protection_kind>
      <liveliness_protection_kind>ENCRYPT</liveliness_protection_kind>
      <rtps_protection_kind>SIGN</rtps_protection_kind>
      <topic_access_rules>
        <topic_rule>
          <topic_expression>*</topic_expression>
          <enable_discovery_protection>true</enable_discovery_protection>
          <enable_liveliness_protection>true</enable_liveliness_protection>
          <enable_read_access_control>true</enable_read_access_control>
          <enable_write_access_control>true</enable_write_access_control>
          <metadata_protection_kind>ENCRYPT</metadata_protection_kind>
          <data_protection_kind>ENCRYPT</data_protection_kind>
        </topic_rule>
      </topic_access_rules>
    </domain_rule>
  </domain_access_rules>
</dds>
)";
}

std::string permissions_xml(const std::string& grant_name, const std::string& subject, const TopicGrants& grants,
                            const Validity& validity) {
  validity.validate();
  std::string x = R"(<?xml version="1.0" encoding="UTF-8"?>
<dds xmlns:xsi="http://www.w3.org/2001/XMLSchema-instance" xsi:noNamespaceSchemaLocation="http://www.omg.org/spec/DDS-SECURITY/20170901/omg_shared_ca_permissions.xsd">
  <permissions>
)";
  x += "    <grant name=\"" + xml_escape(grant_name) + "\">\n";
  x += "      <subject_name>" + xml_escape(subject) + "</subject_name>\n";
  x += "      <validity><not_before>" + iso_time(validity.start_offset_s) + "</not_before><not_after>" +
       iso_time(validity.start_offset_s + validity.duration_s) + "</not_after></validity>\n";
  if (!grants.deny_publish.empty() || !grants.deny_subscribe.empty()) {
    x += "      <deny_rule>\n";
    x += kDomains;
    x += topics_element("publish", grants.deny_publish);
    x += topics_element("subscribe", grants.deny_subscribe);
    x += "      </deny_rule>\n";
  }
  if (!grants.publish.empty() || !grants.subscribe.empty()) {
    x += "      <allow_rule>\n";
    x += kDomains;
    x += topics_element("publish", grants.publish);
    x += topics_element("subscribe", grants.subscribe);
    x += "      </allow_rule>\n";
  }
  x += "      <default>DENY</default>\n    </grant>\n  </permissions>\n</dds>\n";
  return x;
}

std::string smime_sign(const std::string& document, const fs::path& cert_pem_file, const fs::path& key_pem_file) {
  X509Ptr cert = load_cert(cert_pem_file);
  KeyPtr key = load_key(key_pem_file);
  // Clear-signed (detached, multipart/signed) like SROS2: the document stays
  // readable, preceded by a "Content-Type: text/plain" MIME header
  // (PKCS7_TEXT), and the signature follows as a second MIME part.
  const int flags = PKCS7_DETACHED | PKCS7_TEXT;
  BioPtr in(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  Pkcs7Ptr p7(PKCS7_sign(cert.get(), key.get(), nullptr, in.get(), flags));
  if (!p7) {
    fail("S/MIME signing with '" + cert_pem_file.string() + "'");
  }
  BioPtr data(BIO_new_mem_buf(document.data(), static_cast<int>(document.size())));
  BioPtr out(BIO_new(BIO_s_mem()));
  if (SMIME_write_PKCS7(out.get(), p7.get(), data.get(), flags) != 1) {
    fail("writing the S/MIME signature");
  }
  return bio_text(out.get());
}

std::array<std::uint8_t, 6> adjusted_guid_head(const fs::path& cert_pem) {
  X509Ptr cert = load_cert(cert_pem);
  unsigned char md[EVP_MAX_MD_SIZE];
  unsigned int length = 0;
  if (X509_NAME_digest(X509_get_subject_name(cert.get()), EVP_sha256(), md, &length) != 1 || length < 6) {
    fail("hashing the subject name of '" + cert_pem.string() + "'");
  }
  // Bit 0 set, then bits 0..46 of the digest.
  std::array<std::uint8_t, 6> head{};
  std::uint8_t carry = 0x80;
  for (std::size_t i = 0; i < head.size(); ++i) {
    head[i] = static_cast<std::uint8_t>(carry | (md[i] >> 1));
    carry = static_cast<std::uint8_t>(md[i] << 7);
  }
  return head;
}

int begins_handshake(const fs::path& cert_pem, const fs::path& peer_cert_pem) {
  const auto mine = adjusted_guid_head(cert_pem);
  const auto peer = adjusted_guid_head(peer_cert_pem);
  return mine < peer ? 1 : (peer < mine ? -1 : 0);
}

}  // namespace mantis::rmw::keystore
