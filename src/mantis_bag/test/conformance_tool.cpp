// Helper for the JS conformance test (test/js/mcap_conformance.test.js).
//   mcap_conformance_tool write OUTDIR   bags OUTDIR/{none,lz4,zstd} + OUTDIR/expected.json
//   mcap_conformance_tool dump PATH      every message of a bag dir / .mcap as one JSON object
// Messages are CDR (XCDR1 little-endian, header 00 01 00 00, alignment from after the header),
// hand-encoded here on purpose: the JS side decodes them with an independent implementation.
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <string>
#include <vector>

#include "mantis_bag/bag_reader.hpp"
#include "mantis_bag/bag_writer.hpp"

namespace
{

class CdrWriter
{
public:
  CdrWriter() {buf_ = {std::byte{0}, std::byte{1}, std::byte{0}, std::byte{0}};}
  void align(std::size_t n)
  {
    while ((buf_.size() - 4) % n != 0) {buf_.push_back(std::byte{0});}
  }
  template<typename T>
  void put(T v)
  {
    align(sizeof(T));
    const auto * p = reinterpret_cast<const std::byte *>(&v);
    buf_.insert(buf_.end(), p, p + sizeof(T));
  }
  void string(const std::string & s)
  {
    put<std::uint32_t>(static_cast<std::uint32_t>(s.size() + 1));
    const auto * p = reinterpret_cast<const std::byte *>(s.data());
    buf_.insert(buf_.end(), p, p + s.size());
    buf_.push_back(std::byte{0});
  }
  void bytes(const std::vector<std::uint8_t> & b)
  {
    put<std::uint32_t>(static_cast<std::uint32_t>(b.size()));
    for (auto v : b) {buf_.push_back(std::byte{v});}
  }
  const std::vector<std::byte> & data() const {return buf_;}

private:
  std::vector<std::byte> buf_;
};

const char * kStringSchema = "string data\n";
const char * kSampleSchema =
  "builtin_interfaces/Time stamp\n"
  "int32 id\n"
  "float64 value\n"
  "string label\n"
  "uint8[] payload\n"
  "bool flag\n"
  "\n"
  "================================================================================\n"
  "MSG: builtin_interfaces/Time\n"
  "int32 sec\n"
  "uint32 nanosec\n";

int write_bags(const std::filesystem::path & out)
{
  std::filesystem::create_directories(out);
  std::string json = "{\"bags\":[";
  const char * names[] = {"none", "lz4", "zstd"};
  for (int k = 0; k < 3; ++k) {
    mantis_bag::BagWriterOptions o;
    o.uri = out / names[k];
    o.overwrite = true;
    o.compression = mantis_bag::parse_compression(names[k]);
    o.chunk_size = 512;   // several chunks per file
    mantis_bag::BagWriter bag;
    bag.open(o);
    mantis_bag::QosProfile qos;
    qos.durability = mantis_bag::DurabilityPolicy::kTransientLocal;
    qos.depth = 1;
    auto chatter = bag.create_topic({"/chatter", "std_msgs/msg/String", "cdr", {qos},
        "RIHS01_df668c740482bbd48fb39d76a70dfd4bd59db1288021743503259e948f6b1a18", kStringSchema,
        "ros2msg"});
    auto sample = bag.create_topic({"/sample", "mantis_test_msgs/msg/Sample", "cdr",
        {mantis_bag::QosProfile{}}, "", kSampleSchema, "ros2msg"});
    json += std::string(k ? "," : "") + "{\"compression\":\"" + names[k] + "\",\"dir\":\"" +
      (out / names[k]).string() + "\",\"messages\":[";
    for (int i = 0; i < 60; ++i) {
      const std::uint64_t t = 1'700'000'000'000'000'000ULL + static_cast<std::uint64_t>(i) *
        10'000'000ULL;
      const std::uint64_t pub = t - 250'000;
      CdrWriter w;
      std::string entry;
      if (i % 2 == 0) {
        std::string text = "hello " + std::to_string(i) + (i % 4 == 0 ? " \xc3\xa9t\xc3\xa9" : "");
        w.string(text);
        if (auto st = bag.write(chatter, w.data(), t, pub); !st) {
          std::cerr << st.message() << "\n";
          return 1;
        }
        entry = "{\"topic\":\"/chatter\",\"log_time\":\"" + std::to_string(t) +
          "\",\"publish_time\":\"" + std::to_string(pub) + "\",\"fields\":{\"data\":\"hello " +
          std::to_string(i) + (i % 4 == 0 ? " \xc3\xa9t\xc3\xa9" : "") + "\"}}";
      } else {
        const std::int32_t sec = 1'700'000'000 + i;
        const std::uint32_t nsec = static_cast<std::uint32_t>(i) * 1000u;
        const double value = i * 0.25 - 3.0;
        std::vector<std::uint8_t> payload;
        for (int j = 0; j < i % 13; ++j) {payload.push_back(static_cast<std::uint8_t>(i * 7 + j));}
        w.put<std::int32_t>(sec);
        w.put<std::uint32_t>(nsec);
        w.put<std::int32_t>(-i);
        w.put<double>(value);
        w.string("sample-" + std::to_string(i));
        w.bytes(payload);
        w.put<std::uint8_t>(i % 3 == 0 ? 1 : 0);
        if (auto st = bag.write(sample, w.data(), t, pub); !st) {
          std::cerr << st.message() << "\n";
          return 1;
        }
        char v[64];
        std::snprintf(v, sizeof(v), "%.17g", value);
        entry = "{\"topic\":\"/sample\",\"log_time\":\"" + std::to_string(t) +
          "\",\"publish_time\":\"" + std::to_string(pub) + "\",\"fields\":{\"stamp\":{\"sec\":" +
          std::to_string(sec) + ",\"nanosec\":" + std::to_string(nsec) + "},\"id\":" +
          std::to_string(-i) + ",\"value\":" + v + ",\"label\":\"sample-" + std::to_string(i) +
          "\",\"payload\":[";
        for (std::size_t j = 0; j < payload.size(); ++j) {
          if (j > 0) {entry += ',';}
          entry += std::to_string(payload[j]);
        }
        entry += std::string("],\"flag\":") + (i % 3 == 0 ? "true" : "false") + "}}";
      }
      json += (i ? "," : "") + entry;
    }
    bag.close();
    json += "]}";
  }
  json += "]}";
  std::ofstream(out / "expected.json") << json << "\n";
  return 0;
}

int dump(const std::filesystem::path & uri)
{
  mantis_bag::BagReader bag;
  bag.open(uri);
  auto cur = bag.messages();
  mantis_bag::MessageView m;
  std::string out = "{\"messages\":[";
  bool first = true;
  while (true) {
    auto st = cur.next(&m);
    if (st.code() == mantis_bag::Status::Code::kEndOfData) {break;}
    if (!st) {
      std::cerr << st.message() << "\n";
      return 1;
    }
    std::string hex;
    char b[3];
    for (auto x : m.data) {
      std::snprintf(b, sizeof(b), "%02x", static_cast<unsigned>(x));
      hex += b;
    }
    out += std::string(first ? "" : ",") + "{\"topic\":\"" + m.channel->topic +
      "\",\"schema\":\"" + (m.schema ? m.schema->name : "") + "\",\"sequence\":" +
      std::to_string(m.sequence) + ",\"log_time\":\"" + std::to_string(m.log_time) +
      "\",\"publish_time\":\"" + std::to_string(m.publish_time) + "\",\"data\":\"" + hex + "\"}";
    first = false;
  }
  out += "]}";
  std::cout << out << "\n";
  return 0;
}

}  // namespace

int main(int argc, char ** argv)
{
  if (argc != 3 || (std::string(argv[1]) != "write" && std::string(argv[1]) != "dump")) {
    std::cerr << "usage: mcap_conformance_tool write OUTDIR | dump BAG_OR_MCAP\n";
    return 2;
  }
  try {
    return std::string(argv[1]) == "write" ? write_bags(argv[2]) : dump(argv[2]);
  } catch (const std::exception & e) {
    std::cerr << "mcap_conformance_tool: " << e.what() << "\n";
    return 1;
  }
}
