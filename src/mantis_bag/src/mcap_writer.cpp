#include "mantis_bag/mcap_writer.hpp"

#include <spdlog/spdlog.h>

#include <algorithm>
#include <cstring>
#include <set>
#include <stdexcept>

#include "byte_io.hpp"
#include "codec.hpp"
#include "file_output.hpp"

namespace mantis_bag
{

std::string_view compression_name(Compression compression)
{
  switch (compression) {
    case Compression::kLz4: return "lz4";
    case Compression::kZstd: return "zstd";
    case Compression::kNone: break;
  }
  return "";
}

Compression parse_compression(std::string_view name)
{
  if (name.empty() || name == "none") {return Compression::kNone;}
  if (name == "lz4") {return Compression::kLz4;}
  if (name == "zstd") {return Compression::kZstd;}
  throw std::invalid_argument(
          "compression: expected none, lz4 or zstd, got '" + std::string(name) + "'");
}

void McapWriterOptions::validate() const
{
  if (chunk_size == 0) {throw std::invalid_argument("McapWriterOptions.chunk_size: must be > 0");}
  if (write_buffer_size < 4096) {
    throw std::invalid_argument("McapWriterOptions.write_buffer_size: must be >= 4096");
  }
  if (compression == Compression::kZstd && (compression_level < -7 || compression_level > 22)) {
    throw std::invalid_argument("McapWriterOptions.compression_level: zstd level must be -7..22");
  }
  if (compression == Compression::kLz4 && (compression_level < 0 || compression_level > 12)) {
    throw std::invalid_argument("McapWriterOptions.compression_level: lz4 level must be 0..12");
  }
}

namespace
{

template<typename T>
void put(std::byte * p, T v)
{
  std::memcpy(p, &v, sizeof(T));
}

constexpr std::size_t kMessageHeader = 1 + 8 + 2 + 4 + 8 + 8;
constexpr std::size_t kBorrowThreshold = 64 * 1024;

// Schema and Channel records are written twice with the same layout: in the data section when
// added (so a killed writer leaves them ahead of the chunks) and again in the summary.
void append_schema_record(detail::RecordBuilder & b, const Schema & sc)
{
  auto pos = b.begin_record(opcode::kSchema);
  b.u16(sc.id);
  b.str(sc.name);
  b.str(sc.encoding);
  b.str(sc.data);   // uint32 length + bytes, same layout as a String
  b.end_record(pos);
}

void append_channel_record(detail::RecordBuilder & b, const Channel & c)
{
  auto pos = b.begin_record(opcode::kChannel);
  b.u16(c.id);
  b.u16(c.schema_id);
  b.str(c.topic);
  b.str(c.message_encoding);
  b.string_map(c.metadata);
  b.end_record(pos);
}

}  // namespace

struct McapWriter::Impl
{
  McapWriterOptions options;
  std::filesystem::path path;
  detail::FileOutput out;
  std::unique_ptr<detail::Compressor> compressor;
  bool open = false;

  std::vector<Schema> schemas;
  std::vector<Channel> channels;
  Statistics stats;
  std::vector<ChunkIndex> chunk_indexes;
  std::vector<MetadataIndex> metadata_indexes;

  // Open chunk.
  detail::Block chunk;
  std::vector<detail::Borrowed> borrowed;   // caller buffers spliced into `chunk`
  std::uint64_t borrowed_bytes = 0;
  std::uint64_t chunk_logical() const {return chunk.size() + borrowed_bytes;}
  Status write(const MessageRecord & m, const std::shared_ptr<const void> * owner);
  std::uint32_t chunk_crc = 0;
  std::uint64_t chunk_start = UINT64_MAX;
  std::uint64_t chunk_end = 0;
  std::vector<std::vector<std::pair<std::uint64_t, std::uint64_t>>> index_by_channel;
  std::vector<std::uint16_t> chunk_channels;   // channels with entries, in first-use order
  std::vector<bool> channel_present;            // by channel id
  std::set<std::uint16_t> schema_known;
  std::uint16_t next_schema_id = 1;
  std::uint16_t next_channel_id = 0;
  bool channel_known(std::uint16_t id) const
  {
    return id < channel_present.size() && channel_present[id];
  }
  void write_message_indexes(ChunkIndex * ci);
  /// A message of the current chunk at `offset` in it: message index and statistics.
  void account_message(std::uint16_t channel_id, std::uint64_t log_time, std::uint64_t offset)
  {
    auto & idx = index_by_channel[channel_id];
    if (idx.empty()) {chunk_channels.push_back(channel_id);}
    idx.emplace_back(log_time, offset);
    if (stats.message_count == 0) {
      stats.message_start_time = log_time;
      stats.message_end_time = log_time;
    } else {
      stats.message_start_time = std::min(stats.message_start_time, log_time);
      stats.message_end_time = std::max(stats.message_end_time, log_time);
    }
    ++stats.message_count;
    ++stats.channel_message_counts[channel_id];
  }
  std::vector<std::byte> scratch;

  void write_record(const std::vector<std::byte> & rec) {out.write(rec.data(), rec.size());}
  void flush_chunk();
  void require_open(const char * what) const
  {
    if (!open) {throw BagError(std::string("McapWriter::") + what + ": writer is not open");}
  }
};

McapWriter::McapWriter()
: impl_(std::make_unique<Impl>()) {}

McapWriter::~McapWriter()
{
  if (impl_ && impl_->open) {
    try {
      close();
    } catch (const std::exception & e) {
      spdlog::error("mantis_bag: closing {} failed: {}", impl_->path.string(), e.what());
    }
  }
}

void McapWriter::open(const std::filesystem::path & path, const McapWriterOptions & options)
{
  if (impl_->open) {throw BagError("McapWriter::open: already open (" + impl_->path.string() + ")");}
  options.validate();
  auto next = std::make_unique<Impl>();
  next->options = options;
  next->path = path;
  next->out.set_crc_enabled(options.enable_crcs);
  next->out.open(path, options.write_buffer_size);
  if (options.compression != Compression::kNone) {
    next->compressor = std::make_unique<detail::Compressor>(
      options.compression, options.compression_level);
  }
  next->out.write(kMcapMagic, sizeof(kMcapMagic));
  std::vector<std::byte> rec;
  detail::RecordBuilder b(&rec);
  auto pos = b.begin_record(opcode::kHeader);
  b.str(options.profile);
  b.str(options.library);
  b.end_record(pos);
  next->write_record(rec);
  next->open = true;
  impl_ = std::move(next);
}

std::uint16_t McapWriter::add_schema(
  const std::string & name, const std::string & encoding, const std::string & data)
{
  impl_->require_open("add_schema");
  if (impl_->next_schema_id == 0) {throw BagError("McapWriter::add_schema: too many schemas");}
  return add_schema(impl_->next_schema_id, name, encoding, data);
}

std::uint16_t McapWriter::add_schema(
  std::uint16_t id, const std::string & name, const std::string & encoding,
  const std::string & data)
{
  impl_->require_open("add_schema");
  if (id == 0) {throw std::invalid_argument("McapWriter::add_schema: schema id 0 is reserved");}
  if (impl_->schema_known.count(id) > 0) {
    throw std::invalid_argument("McapWriter::add_schema: schema id " + std::to_string(id) +
            " already used (" + name + ")");
  }
  Schema s{id, name, encoding, data};
  std::vector<std::byte> rec;
  detail::RecordBuilder b(&rec);
  append_schema_record(b, s);
  impl_->write_record(rec);
  impl_->schemas.push_back(std::move(s));
  impl_->schema_known.insert(id);
  if (id >= impl_->next_schema_id) {impl_->next_schema_id = static_cast<std::uint16_t>(id + 1);}
  impl_->stats.schema_count = static_cast<std::uint16_t>(impl_->schemas.size());
  return id;
}

std::uint16_t McapWriter::add_channel(
  std::uint16_t schema_id, const std::string & topic, const std::string & message_encoding,
  const std::map<std::string, std::string> & metadata)
{
  impl_->require_open("add_channel");
  if (impl_->next_channel_id >= 65535) {
    throw BagError("McapWriter::add_channel: too many channels");
  }
  return add_channel(impl_->next_channel_id, schema_id, topic, message_encoding, metadata);
}

std::uint16_t McapWriter::add_channel(
  std::uint16_t id, std::uint16_t schema_id, const std::string & topic,
  const std::string & message_encoding, const std::map<std::string, std::string> & metadata)
{
  impl_->require_open("add_channel");
  if (schema_id != 0 && impl_->schema_known.count(schema_id) == 0) {
    throw std::invalid_argument("McapWriter::add_channel: unknown schema id " +
            std::to_string(schema_id) + " for topic " + topic);
  }
  if (impl_->channel_known(id)) {
    throw std::invalid_argument("McapWriter::add_channel: channel id " + std::to_string(id) +
            " already used (" + topic + ")");
  }
  Channel c{id, schema_id, topic, message_encoding, metadata};
  std::vector<std::byte> rec;
  detail::RecordBuilder b(&rec);
  append_channel_record(b, c);
  impl_->write_record(rec);
  impl_->channels.push_back(std::move(c));
  if (impl_->index_by_channel.size() <= id) {
    impl_->index_by_channel.resize(std::size_t{id} + 1);
    impl_->channel_present.resize(std::size_t{id} + 1, false);
  }
  impl_->channel_present[id] = true;
  if (id >= impl_->next_channel_id) {impl_->next_channel_id = static_cast<std::uint16_t>(id + 1);}
  impl_->stats.channel_count = static_cast<std::uint32_t>(impl_->channels.size());
  return id;
}

Status McapWriter::write_chunk_record(
  std::span<const std::byte> record, const ChunkRecordInfo & info)
{
  auto & d = *impl_;
  if (!d.open) {return {Status::Code::kInvalidArgument, "McapWriter::write_chunk_record: not open"};}
  for (const auto & m : info.messages) {
    if (!d.channel_known(m.channel_id)) {
      return {Status::Code::kInvalidArgument, d.path.string() +
        ": copied chunk has a message on unregistered channel id " + std::to_string(m.channel_id)};
    }
  }
  try {
    d.flush_chunk();
    ChunkIndex ci;
    ci.message_start_time = info.message_start_time;
    ci.message_end_time = info.message_end_time;
    ci.chunk_start_offset = d.out.offset();
    ci.chunk_length = record.size();
    ci.compression = info.compression;
    ci.compressed_size = info.compressed_size;
    ci.uncompressed_size = info.uncompressed_size;
    d.out.write(record.data(), record.size());
    for (const auto & m : info.messages) {d.account_message(m.channel_id, m.log_time, m.offset);}
    d.write_message_indexes(&ci);
    d.chunk_indexes.push_back(std::move(ci));
    ++d.stats.chunk_count;
  } catch (const BagError & e) {
    return {Status::Code::kIoError, e.what()};
  }
  return Status::ok();
}

Status McapWriter::write(const MessageRecord & m)
{
  return impl_->write(m, nullptr);
}

Status McapWriter::write(const MessageRecord & m, std::shared_ptr<const void> owner)
{
  return impl_->write(m, &owner);
}

Status McapWriter::Impl::write(const MessageRecord & m, const std::shared_ptr<const void> * owner)
{
  auto & d = *this;
  if (!d.open) {return {Status::Code::kInvalidArgument, "McapWriter::write: writer is not open"};}
  if (!d.channel_known(m.channel_id)) {
    return {Status::Code::kInvalidArgument, d.path.string() + ": write to unknown channel id " +
      std::to_string(m.channel_id)};
  }
  try {
    const std::size_t rec_size = kMessageHeader + m.data.size();
    if (d.chunk_logical() > 0 && d.chunk_logical() + rec_size > d.options.chunk_size) {
      d.flush_chunk();
    }
    const std::uint64_t offset_in_chunk = d.chunk_logical();
    // Large payloads whose owner we may keep go to the file straight from the caller's buffer.
    const bool borrow = owner != nullptr && *owner && !d.compressor &&
      m.data.size() >= kBorrowThreshold;
    std::byte * p = d.chunk.reserve_tail(borrow ? kMessageHeader : rec_size);
    p[0] = std::byte{opcode::kMessage};
    put<std::uint64_t>(p + 1, rec_size - 9);
    put<std::uint16_t>(p + 9, m.channel_id);
    put<std::uint32_t>(p + 11, m.sequence);
    put<std::uint64_t>(p + 15, m.log_time);
    put<std::uint64_t>(p + 23, m.publish_time);
    if (borrow) {
      if (d.options.enable_crcs) {
        d.chunk_crc = detail::crc32_update(d.chunk_crc, p, kMessageHeader);
        d.chunk_crc = detail::crc32_update(d.chunk_crc, m.data.data(), m.data.size());
      }
      d.borrowed.push_back({d.chunk.size(), *owner, m.data.data(), m.data.size()});
      d.borrowed_bytes += m.data.size();
    } else {
      if (!m.data.empty()) {std::memcpy(p + kMessageHeader, m.data.data(), m.data.size());}
      if (d.options.enable_crcs) {d.chunk_crc = detail::crc32_update(d.chunk_crc, p, rec_size);}
    }

    d.account_message(m.channel_id, m.log_time, offset_in_chunk);
    d.chunk_start = std::min(d.chunk_start, m.log_time);
    d.chunk_end = std::max(d.chunk_end, m.log_time);

    if (d.chunk_logical() >= d.options.chunk_size) {d.flush_chunk();}
  } catch (const BagError & e) {
    return {Status::Code::kIoError, e.what()};
  }
  return Status::ok();
}

void McapWriter::Impl::write_message_indexes(ChunkIndex * ci)
{
  const std::uint64_t index_start = out.offset();
  for (std::uint16_t ch : chunk_channels) {
    auto & entries = index_by_channel[ch];
    scratch.clear();
    detail::RecordBuilder mb(&scratch);
    mb.u8(opcode::kMessageIndex);
    mb.u64(2 + 4 + 16 * entries.size());
    mb.u16(ch);
    mb.u32(static_cast<std::uint32_t>(16 * entries.size()));
    for (const auto & [t, off] : entries) {
      mb.u64(t);
      mb.u64(off);
    }
    ci->message_index_offsets[ch] = out.offset();
    out.write(scratch.data(), scratch.size());
    entries.clear();
  }
  ci->message_index_length = out.offset() - index_start;
  chunk_channels.clear();
}

void McapWriter::Impl::flush_chunk()
{
  if (chunk_logical() == 0) {return;}
  // Borrowed buffers only exist for uncompressed chunks (see write()).
  std::span<const std::byte> body(chunk.data(), chunk.size());
  std::span<const std::byte> stored = body;
  if (compressor) {stored = compressor->compress(body);}
  const std::uint64_t body_size = chunk_logical();
  const std::uint64_t stored_size = compressor ? stored.size() : body_size;
  const std::string comp(compression_name(options.compression));

  ChunkIndex ci;
  ci.message_start_time = chunk_start;
  ci.message_end_time = chunk_end;
  ci.chunk_start_offset = out.offset();
  ci.compression = comp;
  ci.compressed_size = stored_size;
  ci.uncompressed_size = body_size;

  scratch.clear();
  detail::RecordBuilder b(&scratch);
  b.u8(opcode::kChunk);
  const std::uint64_t content_len = 8 + 8 + 8 + 4 + 4 + comp.size() + 8 + stored_size;
  b.u64(content_len);
  b.u64(chunk_start);
  b.u64(chunk_end);
  b.u64(body_size);
  b.u32(options.enable_crcs ? chunk_crc : 0);
  b.str(comp);
  b.u64(stored_size);
  out.write(scratch.data(), scratch.size());
  if (!compressor) {
    // Hand the body to the write thread; continue in a recycled buffer.
    chunk = out.write_owned(std::move(chunk), std::move(borrowed), chunk_crc, options.enable_crcs);
    borrowed.clear();
    borrowed_bytes = 0;
  } else {
    out.write(stored.data(), stored.size());
  }
  ci.chunk_length = out.offset() - ci.chunk_start_offset;

  write_message_indexes(&ci);
  chunk_indexes.push_back(std::move(ci));
  ++stats.chunk_count;

  chunk.clear();
  chunk_channels.clear();
  chunk_crc = 0;
  chunk_start = UINT64_MAX;
  chunk_end = 0;
}

void McapWriter::add_metadata(
  const std::string & name, const std::map<std::string, std::string> & values)
{
  impl_->require_open("add_metadata");
  std::vector<std::byte> rec;
  detail::RecordBuilder b(&rec);
  auto pos = b.begin_record(opcode::kMetadata);
  b.str(name);
  b.string_map(values);
  b.end_record(pos);
  impl_->metadata_indexes.push_back({impl_->out.offset(), rec.size(), name});
  impl_->write_record(rec);
  ++impl_->stats.metadata_count;
}

void McapWriter::close()
{
  auto & d = *impl_;
  if (!d.open) {return;}
  d.open = false;
  d.flush_chunk();

  std::vector<std::byte> rec;
  detail::RecordBuilder b(&rec);
  b.u8(opcode::kDataEnd);
  b.u64(4);
  b.u32(d.options.enable_crcs ? d.out.crc() : 0);
  d.write_record(rec);

  // Summary section, built in memory so its CRC covers exactly what is written.
  const std::uint64_t summary_start = d.out.offset();
  std::vector<std::byte> sum;
  detail::RecordBuilder s(&sum);
  struct Group { std::uint8_t op; std::uint64_t start; std::uint64_t length; };
  std::vector<Group> groups;
  auto group = [&](std::uint8_t op, auto && body) {
      std::uint64_t start = sum.size();
      body();
      if (sum.size() > start) {groups.push_back({op, summary_start + start, sum.size() - start});}
    };
  group(opcode::kSchema, [&] {
      for (const auto & sc : d.schemas) {append_schema_record(s, sc);}
    });
  group(opcode::kChannel, [&] {
      for (const auto & c : d.channels) {append_channel_record(s, c);}
    });
  group(opcode::kStatistics, [&] {
      const auto & st = d.stats;
      auto p = s.begin_record(opcode::kStatistics);
      s.u64(st.message_count);
      s.u16(st.schema_count);
      s.u32(st.channel_count);
      s.u32(st.attachment_count);
      s.u32(st.metadata_count);
      s.u32(st.chunk_count);
      s.u64(st.message_start_time);
      s.u64(st.message_end_time);
      s.u32(static_cast<std::uint32_t>(st.channel_message_counts.size() * 10));
      for (const auto & [ch, n] : st.channel_message_counts) {
        s.u16(ch);
        s.u64(n);
      }
      s.end_record(p);
    });
  group(opcode::kChunkIndex, [&] {
      for (const auto & ci : d.chunk_indexes) {
        auto p = s.begin_record(opcode::kChunkIndex);
        s.u64(ci.message_start_time);
        s.u64(ci.message_end_time);
        s.u64(ci.chunk_start_offset);
        s.u64(ci.chunk_length);
        s.u32(static_cast<std::uint32_t>(ci.message_index_offsets.size() * 10));
        for (const auto & [ch, off] : ci.message_index_offsets) {
          s.u16(ch);
          s.u64(off);
        }
        s.u64(ci.message_index_length);
        s.str(ci.compression);
        s.u64(ci.compressed_size);
        s.u64(ci.uncompressed_size);
        s.end_record(p);
      }
    });
  group(opcode::kMetadataIndex, [&] {
      for (const auto & mi : d.metadata_indexes) {
        auto p = s.begin_record(opcode::kMetadataIndex);
        s.u64(mi.offset);
        s.u64(mi.length);
        s.str(mi.name);
        s.end_record(p);
      }
    });
  const std::uint64_t summary_offset_start = summary_start + sum.size();
  for (const auto & g : groups) {
    auto p = s.begin_record(opcode::kSummaryOffset);
    s.u8(g.op);
    s.u64(g.start);
    s.u64(g.length);
    s.end_record(p);
  }
  s.u8(opcode::kFooter);
  s.u64(8 + 8 + 4);
  s.u64(summary_start);
  s.u64(summary_offset_start);
  std::uint32_t crc = d.options.enable_crcs ? detail::crc32_update(0, sum.data(), sum.size()) : 0;
  s.u32(crc);
  s.bytes(kMcapMagic, sizeof(kMcapMagic));
  d.out.write(sum.data(), sum.size());
  d.out.close();
}

bool McapWriter::is_open() const {return impl_->open;}

std::uint64_t McapWriter::bytes_written() const
{
  return impl_->out.offset() + impl_->chunk_logical();
}

const Statistics & McapWriter::statistics() const {return impl_->stats;}

const std::filesystem::path & McapWriter::path() const {return impl_->path;}

}  // namespace mantis_bag
