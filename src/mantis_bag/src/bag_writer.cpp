#include "mantis_bag/bag_writer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <stdexcept>
#include <unordered_map>

#include "mantis_bag/mcap_writer.hpp"

namespace mantis_bag
{

void BagWriterOptions::validate() const
{
  if (uri.empty()) {throw std::invalid_argument("BagWriterOptions.uri: must not be empty");}
  if (chunk_size == 0) {throw std::invalid_argument("BagWriterOptions.chunk_size: must be > 0");}
  McapWriterOptions w;
  w.compression = compression;
  w.compression_level = compression_level;
  w.chunk_size = chunk_size;
  w.validate();
}

struct BagWriter::Impl
{
  BagWriterOptions options;
  std::filesystem::path dir;
  std::string base_name;
  bool open = false;

  std::vector<TopicInfo> topics;
  std::unordered_map<std::string, std::size_t> topic_by_name;
  std::vector<std::uint64_t> topic_counts;

  McapWriter writer;
  std::size_t file_number = 0;
  std::vector<std::uint16_t> channel_of_topic;   // for the open file; UINT16_MAX = not yet
  std::unordered_map<std::string, std::uint16_t> schema_of_type;
  FileInformation current;
  std::uint64_t current_end = 0;
  std::vector<FileInformation> closed_files;
  std::uint64_t bag_start = UINT64_MAX;
  std::uint64_t bag_end = 0;
  std::uint64_t message_count = 0;

  void open_file();
  void close_file();
  void add_topic_to_file(std::size_t index);
  BagMetadata build_metadata(bool include_current) const;
  Status write(
    TopicHandle topic, std::span<const std::byte> data, const std::shared_ptr<const void> * owner,
    std::uint64_t receive_time_ns, std::uint64_t send_time_ns);
};

void BagWriter::Impl::add_topic_to_file(std::size_t index)
{
  const TopicInfo & t = topics[index];
  std::uint16_t schema_id = 0;
  auto it = schema_of_type.find(t.type);
  if (it != schema_of_type.end()) {
    schema_id = it->second;
  } else {
    schema_id = writer.add_schema(t.type, t.schema_encoding, t.schema_text);
    schema_of_type[t.type] = schema_id;
  }
  std::map<std::string, std::string> meta;
  meta["offered_qos_profiles"] = qos_profiles_to_yaml(t.offered_qos_profiles);
  meta["topic_type_hash"] = t.type_description_hash;
  channel_of_topic[index] = writer.add_channel(schema_id, t.name, t.serialization_format, meta);
}

void BagWriter::Impl::open_file()
{
  McapWriterOptions w;
  w.compression = options.compression;
  w.compression_level = options.compression_level;
  w.chunk_size = options.chunk_size;
  const std::string file = base_name + "_" + std::to_string(file_number) + ".mcap";
  writer.open(dir / file, w);
  current = FileInformation{};
  current.path = file;
  current_end = 0;
  schema_of_type.clear();
  channel_of_topic.assign(topics.size(), UINT16_MAX);
  for (std::size_t i = 0; i < topics.size(); ++i) {add_topic_to_file(i);}
}

void BagWriter::Impl::close_file()
{
  if (!writer.is_open()) {return;}
  BagMetadata md = build_metadata(true);
  writer.add_metadata(kRosbag2MetadataName, {{kRosbag2MetadataKey, metadata_to_yaml(md)}});
  writer.close();
  closed_files.push_back(current);
  ++file_number;
}

BagMetadata BagWriter::Impl::build_metadata(bool include_current) const
{
  BagMetadata m;
  m.storage_identifier = "mcap";
  m.ros_distro = options.ros_distro;
  m.custom_data = options.custom_data;
  m.message_count = message_count;
  if (message_count > 0) {
    m.starting_time_ns = bag_start;
    m.duration_ns = bag_end - bag_start;
  }
  for (std::size_t i = 0; i < topics.size(); ++i) {
    TopicWithMessageCount t;
    t.topic_metadata.name = topics[i].name;
    t.topic_metadata.type = topics[i].type;
    t.topic_metadata.serialization_format = topics[i].serialization_format;
    t.topic_metadata.offered_qos_profiles = topics[i].offered_qos_profiles;
    t.topic_metadata.type_description_hash = topics[i].type_description_hash;
    t.message_count = topic_counts[i];
    m.topics_with_message_count.push_back(std::move(t));
  }
  m.files = closed_files;
  if (include_current && writer.is_open()) {m.files.push_back(current);}
  for (const auto & f : m.files) {m.relative_file_paths.push_back(f.path);}
  return m;
}

BagWriter::BagWriter()
: impl_(std::make_unique<Impl>()) {}

BagWriter::~BagWriter()
{
  if (impl_ && impl_->open) {
    try {
      close();
    } catch (const std::exception & e) {
      spdlog::error("mantis_bag: closing bag {} failed: {}", impl_->dir.string(), e.what());
    }
  }
}

void BagWriter::open(const BagWriterOptions & options)
{
  if (impl_->open) {throw BagError("BagWriter::open: already open (" + impl_->dir.string() + ")");}
  options.validate();
  auto next = std::make_unique<Impl>();
  next->options = options;
  next->dir = options.uri;
  std::error_code ec;
  if (std::filesystem::exists(next->dir, ec)) {
    if (!options.overwrite) {
      throw std::invalid_argument("BagWriterOptions.uri: " + next->dir.string() +
              " already exists (set overwrite to replace it)");
    }
    std::filesystem::remove_all(next->dir, ec);
    if (ec) {throw BagError(next->dir.string() + ": cannot remove: " + ec.message());}
  }
  std::filesystem::create_directories(next->dir, ec);
  if (ec) {throw BagError(next->dir.string() + ": cannot create directory: " + ec.message());}
  next->base_name = std::filesystem::absolute(next->dir).lexically_normal().filename().string();
  if (next->base_name.empty()) {
    next->base_name =
      std::filesystem::absolute(next->dir).lexically_normal().parent_path().filename().string();
  }
  next->open_file();
  next->open = true;
  impl_ = std::move(next);
}

TopicHandle BagWriter::create_topic(const TopicInfo & topic)
{
  auto & d = *impl_;
  if (!d.open) {throw BagError("BagWriter::create_topic: bag is not open");}
  if (topic.name.empty()) {throw std::invalid_argument("TopicInfo.name: must not be empty");}
  if (topic.type.empty()) {
    throw std::invalid_argument("TopicInfo.type: must not be empty (topic " + topic.name + ")");
  }
  auto it = d.topic_by_name.find(topic.name);
  if (it != d.topic_by_name.end()) {
    if (d.topics[it->second].type != topic.type) {
      throw std::invalid_argument("TopicInfo: topic " + topic.name + " already declared with type " +
              d.topics[it->second].type + ", not " + topic.type);
    }
    return {it->second};
  }
  const std::size_t index = d.topics.size();
  d.topics.push_back(topic);
  d.topic_counts.push_back(0);
  d.topic_by_name[topic.name] = index;
  d.channel_of_topic.push_back(UINT16_MAX);
  d.add_topic_to_file(index);
  return {index};
}

Status BagWriter::write(
  TopicHandle topic, std::span<const std::byte> data, std::uint64_t receive_time_ns,
  std::uint64_t send_time_ns)
{
  return impl_->write(topic, data, nullptr, receive_time_ns, send_time_ns);
}

Status BagWriter::write(
  TopicHandle topic, std::shared_ptr<const std::vector<std::byte>> data,
  std::uint64_t receive_time_ns, std::uint64_t send_time_ns)
{
  if (!data) {return {Status::Code::kInvalidArgument, "BagWriter::write: null message buffer"};}
  std::span<const std::byte> bytes(data->data(), data->size());
  return write(topic, bytes, std::shared_ptr<const void>(std::move(data)), receive_time_ns,
           send_time_ns);
}

Status BagWriter::write(
  TopicHandle topic, std::span<const std::byte> data, std::shared_ptr<const void> owner,
  std::uint64_t receive_time_ns, std::uint64_t send_time_ns)
{
  if (!owner) {return {Status::Code::kInvalidArgument, "BagWriter::write: null buffer owner"};}
  return impl_->write(topic, data, &owner, receive_time_ns, send_time_ns);
}

Status BagWriter::Impl::write(
  TopicHandle topic, std::span<const std::byte> data, const std::shared_ptr<const void> * owner,
  std::uint64_t receive_time_ns, std::uint64_t send_time_ns)
{
  auto & d = *this;
  if (!d.open) {return {Status::Code::kInvalidArgument, "BagWriter::write: bag is not open"};}
  if (topic.index >= d.topics.size()) {
    return {Status::Code::kInvalidArgument, "BagWriter::write: invalid topic handle"};
  }
  try {
    const bool size_full = d.options.max_bagfile_size > 0 && d.current.message_count > 0 &&
      d.writer.bytes_written() >= d.options.max_bagfile_size;
    const bool time_full = d.options.max_bagfile_duration_ns > 0 && d.current.message_count > 0 &&
      receive_time_ns >= d.current.starting_time_ns &&
      receive_time_ns - d.current.starting_time_ns >= d.options.max_bagfile_duration_ns;
    if (size_full || time_full) {
      d.close_file();
      d.open_file();
    }
  } catch (const std::exception & e) {
    return {Status::Code::kIoError, std::string("splitting bag ") + d.dir.string() + ": " + e.what()};
  }
  MessageRecord rec;
  rec.channel_id = d.channel_of_topic[topic.index];
  rec.sequence = 0;
  rec.log_time = receive_time_ns;
  rec.publish_time = send_time_ns;
  rec.data = data;
  Status st = owner ? d.writer.write(rec, *owner) : d.writer.write(rec);
  if (!st) {return st;}
  auto & f = d.current;
  if (f.message_count == 0) {
    f.starting_time_ns = receive_time_ns;
    d.current_end = receive_time_ns;
  } else {
    f.starting_time_ns = std::min(f.starting_time_ns, receive_time_ns);
    d.current_end = std::max(d.current_end, receive_time_ns);
  }
  f.duration_ns = d.current_end - f.starting_time_ns;
  ++f.message_count;
  d.bag_start = std::min(d.bag_start, receive_time_ns);
  d.bag_end = std::max(d.bag_end, receive_time_ns);
  ++d.message_count;
  ++d.topic_counts[topic.index];
  return Status::ok();
}

Status BagWriter::write(
  const std::string & topic_name, std::span<const std::byte> data,
  std::uint64_t receive_time_ns, std::uint64_t send_time_ns)
{
  auto it = impl_->topic_by_name.find(topic_name);
  if (it == impl_->topic_by_name.end()) {
    return {Status::Code::kInvalidArgument, "BagWriter::write: topic " + topic_name +
      " was not declared with create_topic"};
  }
  return write(TopicHandle{it->second}, data, receive_time_ns, send_time_ns);
}

void BagWriter::close()
{
  auto & d = *impl_;
  if (!d.open) {return;}
  d.open = false;
  d.close_file();
  write_metadata_file(d.dir, d.build_metadata(false));
}

BagMetadata BagWriter::metadata() const {return impl_->build_metadata(true);}

const std::filesystem::path & BagWriter::directory() const {return impl_->dir;}

}  // namespace mantis_bag
