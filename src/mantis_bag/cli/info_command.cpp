#include <cinttypes>
#include <cstdio>
#include <iostream>
#include <memory>
#include <string>

#include "commands.hpp"
#include "mantis_bag/bag_reader.hpp"

namespace mantis_bag::cli
{

namespace
{

std::string json_escape(const std::string & s)
{
  std::string o;
  for (char c : s) {
    switch (c) {
      case '"': o += "\\\""; break;
      case '\\': o += "\\\\"; break;
      case '\n': o += "\\n"; break;
      default:
        if (static_cast<unsigned char>(c) < 0x20) {
          char b[8];
          std::snprintf(b, sizeof(b), "\\u%04x", c);
          o += b;
        } else {
          o += c;
        }
    }
  }
  return o;
}

std::string to_json(const BagReport & r)
{
  std::string o = "{";
  o += "\"uri\":\"" + json_escape(r.uri.string()) + "\"";
  o += ",\"storage_identifier\":\"" + json_escape(r.storage_identifier) + "\"";
  o += ",\"start_time_ns\":" + std::to_string(r.start_time);
  o += ",\"end_time_ns\":" + std::to_string(r.end_time);
  o += ",\"duration_ns\":" + std::to_string(r.end_time - r.start_time);
  o += ",\"message_count\":" + std::to_string(r.message_count);
  o += ",\"size_bytes\":" + std::to_string(r.size_bytes);
  o += ",\"metadata_consistent\":" + std::string(r.metadata_consistent ? "true" : "false");
  o += ",\"topics\":[";
  for (std::size_t i = 0; i < r.topics.size(); ++i) {
    const auto & t = r.topics[i];
    o += (i ? "," : "") + std::string("{\"name\":\"") + json_escape(t.name) + "\",\"type\":\"" +
      json_escape(t.type) + "\",\"serialization_format\":\"" +
      json_escape(t.serialization_format) + "\",\"message_count\":" +
      std::to_string(t.message_count) + "}";
  }
  o += "],\"files\":[";
  for (std::size_t i = 0; i < r.files.size(); ++i) {
    const auto & f = r.files[i];
    o += (i ? "," : "") + std::string("{\"path\":\"") + json_escape(f.path.string()) +
      "\",\"size_bytes\":" + std::to_string(f.size_bytes) + ",\"message_count\":" +
      std::to_string(f.message_count) + ",\"chunk_count\":" + std::to_string(f.chunk_count) +
      ",\"from_summary\":" + (f.from_summary ? "true" : "false") + ",\"compression\":{";
    bool first = true;
    for (const auto & [k, n] : f.chunks_by_compression) {
      o += (first ? "" : ",") + std::string("\"") + k + "\":" + std::to_string(n);
      first = false;
    }
    o += "}}";
  }
  o += "],\"warnings\":[";
  for (std::size_t i = 0; i < r.warnings.size(); ++i) {
    o += (i ? "," : "") + std::string("\"") + json_escape(r.warnings[i]) + "\"";
  }
  o += "]}";
  return o;
}

}  // namespace

void register_info(CLI::App & app, ExitCode & exit_code)
{
  struct Args
  {
    std::string uri;
    bool verify = false;
    bool json = false;
  };
  auto args = std::make_shared<Args>();
  CLI::App * sub = app.add_subcommand("info",
      "Print duration, start/end, per-topic message counts and types, sizes, chunk compression "
      "and files of a bag directory (rosbag2 layout) or a single .mcap file. Exit status: 0 ok, "
      "2 unreadable or corrupt (the message names file and byte offset), 3 metadata.yaml "
      "disagrees with the files (run `mantis-bag reindex`).");
  sub->add_option("uri", args->uri, "bag directory or .mcap file")->required();
  sub->add_flag("--verify", args->verify,
      "also read every file fully, checking all records, chunk and data-section CRCs");
  sub->add_flag("--json", args->json, "print one JSON object instead of the table");
  sub->callback([args, &exit_code] {
      try {
        BagReport r = describe_bag(args->uri, args->verify);
        std::cout << (args->json ? to_json(r) + "\n" : format_report(r));
        exit_code.value = r.metadata_consistent ? 0 : 3;
        if (args->verify && !args->json) {std::cout << "Verify:            ok\n";}
      } catch (const std::exception & e) {
        std::cerr << "mantis-bag info: " << e.what() << "\n";
        exit_code.value = 2;
      }
    });
}

}  // namespace mantis_bag::cli
