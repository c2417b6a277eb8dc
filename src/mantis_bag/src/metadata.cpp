#include "mantis_bag/metadata.hpp"

#include <fstream>
#include <sstream>
#include <stdexcept>

#include "mantis_bag/status.hpp"
#include "yaml_nodes.hpp"

namespace mantis_bag
{

namespace
{

YAML::Node need(const YAML::Node & parent, const char * key, const std::string & where)
{
  YAML::Node n = parent[key];
  if (!n) {throw std::invalid_argument(where + "." + key + ": missing");}
  return n;
}

template<typename T>
T get(const YAML::Node & parent, const char * key, const std::string & where)
{
  YAML::Node n = need(parent, key, where);
  if (!n.IsScalar()) {throw std::invalid_argument(where + "." + key + ": expected a scalar");}
  try {
    return n.as<T>();
  } catch (const YAML::Exception &) {
    throw std::invalid_argument(where + "." + key + ": cannot read '" + n.Scalar() + "'");
  }
}

std::string get_string_or_empty(const YAML::Node & parent, const char * key, const std::string & where)
{
  YAML::Node n = parent[key];
  if (!n || n.IsNull()) {return "";}
  if (!n.IsScalar()) {throw std::invalid_argument(where + "." + key + ": expected a string");}
  return n.Scalar();
}

}  // namespace

std::string metadata_to_yaml(const BagMetadata & m)
{
  YAML::Emitter out;
  out << YAML::BeginMap << YAML::Key << "rosbag2_bagfile_information" << YAML::Value;
  out << YAML::BeginMap;
  out << YAML::Key << "version" << YAML::Value << m.version;
  out << YAML::Key << "storage_identifier" << YAML::Value << m.storage_identifier;
  out << YAML::Key << "duration" << YAML::Value << YAML::BeginMap
      << YAML::Key << "nanoseconds" << YAML::Value << m.duration_ns << YAML::EndMap;
  out << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap
      << YAML::Key << "nanoseconds_since_epoch" << YAML::Value << m.starting_time_ns
      << YAML::EndMap;
  out << YAML::Key << "message_count" << YAML::Value << m.message_count;
  out << YAML::Key << "topics_with_message_count" << YAML::Value << YAML::BeginSeq;
  for (const auto & t : m.topics_with_message_count) {
    const auto & tm = t.topic_metadata;
    out << YAML::BeginMap << YAML::Key << "topic_metadata" << YAML::Value << YAML::BeginMap;
    out << YAML::Key << "name" << YAML::Value << tm.name;
    out << YAML::Key << "type" << YAML::Value << tm.type;
    out << YAML::Key << "serialization_format" << YAML::Value << tm.serialization_format;
    out << YAML::Key << "offered_qos_profiles" << YAML::Value;
    detail::emit_qos_profiles(out, tm.offered_qos_profiles);
    out << YAML::Key << "type_description_hash" << YAML::Value << tm.type_description_hash;
    out << YAML::EndMap;
    out << YAML::Key << "message_count" << YAML::Value << t.message_count << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "compression_format" << YAML::Value << m.compression_format;
  out << YAML::Key << "compression_mode" << YAML::Value << m.compression_mode;
  out << YAML::Key << "relative_file_paths" << YAML::Value << YAML::BeginSeq;
  for (const auto & p : m.relative_file_paths) {out << p;}
  out << YAML::EndSeq;
  out << YAML::Key << "files" << YAML::Value << YAML::BeginSeq;
  for (const auto & f : m.files) {
    out << YAML::BeginMap;
    out << YAML::Key << "path" << YAML::Value << f.path;
    out << YAML::Key << "starting_time" << YAML::Value << YAML::BeginMap
        << YAML::Key << "nanoseconds_since_epoch" << YAML::Value << f.starting_time_ns
        << YAML::EndMap;
    out << YAML::Key << "duration" << YAML::Value << YAML::BeginMap
        << YAML::Key << "nanoseconds" << YAML::Value << f.duration_ns << YAML::EndMap;
    out << YAML::Key << "message_count" << YAML::Value << f.message_count;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
  out << YAML::Key << "custom_data" << YAML::Value;
  if (m.custom_data.empty()) {
    out << YAML::Null;
  } else {
    out << YAML::BeginMap;
    for (const auto & [k, v] : m.custom_data) {out << YAML::Key << k << YAML::Value << v;}
    out << YAML::EndMap;
  }
  out << YAML::Key << "ros_distro" << YAML::Value << m.ros_distro;
  out << YAML::EndMap << YAML::EndMap;
  return std::string(out.c_str()) + "\n";
}

BagMetadata metadata_from_yaml(const std::string & text, const std::string & source)
{
  YAML::Node root;
  try {
    root = YAML::Load(text);
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument(source + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) {throw std::invalid_argument(source + ": expected a YAML map");}
  const std::string w = source + ": rosbag2_bagfile_information";
  YAML::Node info = root["rosbag2_bagfile_information"];
  if (!info || !info.IsMap()) {throw std::invalid_argument(w + ": missing or not a map");}
  BagMetadata m;
  m.version = get<int>(info, "version", w);
  m.storage_identifier = get<std::string>(info, "storage_identifier", w);
  m.duration_ns = get<std::uint64_t>(need(info, "duration", w), "nanoseconds", w + ".duration");
  m.starting_time_ns = get<std::uint64_t>(need(info, "starting_time", w),
      "nanoseconds_since_epoch", w + ".starting_time");
  m.message_count = get<std::uint64_t>(info, "message_count", w);
  YAML::Node topics = info["topics_with_message_count"];
  if (topics && !topics.IsNull()) {
    if (!topics.IsSequence()) {throw std::invalid_argument(w + ".topics_with_message_count: expected a list");}
    for (std::size_t i = 0; i < topics.size(); ++i) {
      const std::string tw = w + ".topics_with_message_count[" + std::to_string(i) + "]";
      TopicWithMessageCount t;
      YAML::Node tm = need(topics[i], "topic_metadata", tw);
      const std::string mw = tw + ".topic_metadata";
      t.topic_metadata.name = get<std::string>(tm, "name", mw);
      t.topic_metadata.type = get<std::string>(tm, "type", mw);
      t.topic_metadata.serialization_format = get<std::string>(tm, "serialization_format", mw);
      t.topic_metadata.offered_qos_profiles =
        detail::parse_qos_profiles(tm["offered_qos_profiles"], mw + ".offered_qos_profiles");
      t.topic_metadata.type_description_hash = get_string_or_empty(tm, "type_description_hash", mw);
      t.message_count = get<std::uint64_t>(topics[i], "message_count", tw);
      m.topics_with_message_count.push_back(std::move(t));
    }
  }
  m.compression_format = get_string_or_empty(info, "compression_format", w);
  m.compression_mode = get_string_or_empty(info, "compression_mode", w);
  YAML::Node rel = info["relative_file_paths"];
  if (rel && !rel.IsNull()) {
    if (!rel.IsSequence()) {throw std::invalid_argument(w + ".relative_file_paths: expected a list");}
    for (std::size_t i = 0; i < rel.size(); ++i) {
      if (!rel[i].IsScalar()) {
        throw std::invalid_argument(w + ".relative_file_paths[" + std::to_string(i) +
                "]: expected a string");
      }
      m.relative_file_paths.push_back(rel[i].Scalar());
    }
  }
  YAML::Node files = info["files"];
  if (files && !files.IsNull()) {
    if (!files.IsSequence()) {throw std::invalid_argument(w + ".files: expected a list");}
    for (std::size_t i = 0; i < files.size(); ++i) {
      const std::string fw = w + ".files[" + std::to_string(i) + "]";
      FileInformation f;
      f.path = get<std::string>(files[i], "path", fw);
      f.starting_time_ns = get<std::uint64_t>(need(files[i], "starting_time", fw),
          "nanoseconds_since_epoch", fw + ".starting_time");
      f.duration_ns = get<std::uint64_t>(need(files[i], "duration", fw), "nanoseconds",
          fw + ".duration");
      f.message_count = get<std::uint64_t>(files[i], "message_count", fw);
      m.files.push_back(std::move(f));
    }
  }
  YAML::Node custom = info["custom_data"];
  if (custom && !custom.IsNull()) {
    if (!custom.IsMap()) {throw std::invalid_argument(w + ".custom_data: expected a map");}
    for (const auto & kv : custom) {
      if (!kv.second.IsScalar()) {
        throw std::invalid_argument(w + ".custom_data." + kv.first.as<std::string>() +
                ": expected a string");
      }
      m.custom_data[kv.first.as<std::string>()] = kv.second.Scalar();
    }
  }
  m.ros_distro = get_string_or_empty(info, "ros_distro", w);
  return m;
}

BagMetadata read_metadata_file(const std::filesystem::path & bag_dir)
{
  const auto path = bag_dir / kMetadataFileName;
  std::ifstream in(path, std::ios::binary);
  if (!in) {throw BagError(path.string() + ": cannot open");}
  std::ostringstream ss;
  ss << in.rdbuf();
  return metadata_from_yaml(ss.str(), path.string());
}

void write_metadata_file(const std::filesystem::path & bag_dir, const BagMetadata & metadata)
{
  const auto path = bag_dir / kMetadataFileName;
  const auto tmp = bag_dir / (std::string(kMetadataFileName) + ".tmp");
  {
    std::ofstream out(tmp, std::ios::binary | std::ios::trunc);
    if (!out) {throw BagError(tmp.string() + ": cannot create");}
    out << metadata_to_yaml(metadata);
    out.flush();
    if (!out) {throw BagError(tmp.string() + ": write failed");}
  }
  std::error_code ec;
  std::filesystem::rename(tmp, path, ec);
  if (ec) {throw BagError(path.string() + ": cannot replace: " + ec.message());}
}

}  // namespace mantis_bag
