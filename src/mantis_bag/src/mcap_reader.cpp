#include "mantis_bag/mcap_reader.hpp"

#include <fcntl.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <queue>
#include <unordered_map>
#include <unordered_set>

#include "byte_io.hpp"
#include "codec.hpp"

namespace mantis_bag
{

namespace
{

constexpr std::uint64_t kFooterRecordSize = 1 + 8 + 8 + 8 + 4;
constexpr std::uint64_t kMessageFixed = 2 + 4 + 8 + 8;
// Room for a chunk record's own fields on top of its records.
constexpr std::uint64_t kChunkHeaderSlack = 4096;
// Records other than chunks and skipped ones (schemas, channels, metadata) are read whole;
// a larger declared length is treated as hostile.
constexpr std::uint64_t kMaxSmallRecord = std::uint64_t{256} << 20;

std::string at(const std::string & name, std::uint64_t offset)
{
  return name + " at offset " + std::to_string(offset);
}

// ---------------------------------------------------------------- byte sources
class ByteSource
{
public:
  virtual ~ByteSource() = default;
  virtual std::uint64_t size() const = 0;
  virtual void read(std::uint64_t offset, std::size_t n, std::byte * dst) const = 0;
};

class FileSource : public ByteSource
{
public:
  explicit FileSource(const std::filesystem::path & path)
  : name_(path.string())
  {
    fd_ = ::open(name_.c_str(), O_RDONLY | O_CLOEXEC);
    if (fd_ < 0) {throw BagError(name_ + ": cannot open: " + std::strerror(errno));}
    struct stat st {};
    if (::fstat(fd_, &st) != 0 || !S_ISREG(st.st_mode)) {
      ::close(fd_);
      throw BagError(name_ + ": not a regular file");
    }
    size_ = static_cast<std::uint64_t>(st.st_size);
  }
  ~FileSource() override {::close(fd_);}
  std::uint64_t size() const override {return size_;}
  void read(std::uint64_t offset, std::size_t n, std::byte * dst) const override
  {
    while (n > 0) {
      ssize_t got = ::pread(fd_, dst, n, static_cast<off_t>(offset));
      if (got < 0 && errno == EINTR) {continue;}
      if (got <= 0) {
        throw BagError(name_ + ": read failed at offset " + std::to_string(offset) +
                (got < 0 ? std::string(": ") + std::strerror(errno) : ": unexpected end of file"));
      }
      dst += got;
      offset += static_cast<std::uint64_t>(got);
      n -= static_cast<std::size_t>(got);
    }
  }

private:
  std::string name_;
  int fd_ = -1;
  std::uint64_t size_ = 0;
};

class MemorySource : public ByteSource
{
public:
  explicit MemorySource(std::span<const std::byte> bytes)
  : data_(bytes.begin(), bytes.end()) {}
  std::uint64_t size() const override {return data_.size();}
  void read(std::uint64_t offset, std::size_t n, std::byte * dst) const override
  {
    if (n > 0) {std::memcpy(dst, data_.data() + offset, n);}
  }

private:
  std::vector<std::byte> data_;
};

// ---------------------------------------------------------------- record parsers
Schema parse_schema(detail::Parser & p)
{
  Schema s;
  s.id = p.u16();
  s.name = p.str("schema name");
  s.encoding = p.str("schema encoding");
  s.data = p.str("schema data");
  return s;
}

Channel parse_channel(detail::Parser & p)
{
  Channel c;
  c.id = p.u16();
  c.schema_id = p.u16();
  c.topic = p.str("channel topic");
  c.message_encoding = p.str("channel message_encoding");
  c.metadata = p.string_map("channel metadata");
  return c;
}

Statistics parse_statistics(detail::Parser & p)
{
  Statistics s;
  s.message_count = p.u64();
  s.schema_count = p.u16();
  s.channel_count = p.u32();
  s.attachment_count = p.u32();
  s.metadata_count = p.u32();
  s.chunk_count = p.u32();
  s.message_start_time = p.u64();
  s.message_end_time = p.u64();
  detail::Parser m = p.block("statistics channel_message_counts");
  while (!m.empty()) {
    std::uint16_t ch = m.u16();
    s.channel_message_counts[ch] = m.u64();
  }
  return s;
}

ChunkIndex parse_chunk_index(detail::Parser & p)
{
  ChunkIndex c;
  c.message_start_time = p.u64();
  c.message_end_time = p.u64();
  c.chunk_start_offset = p.u64();
  c.chunk_length = p.u64();
  detail::Parser m = p.block("chunk index message_index_offsets");
  while (!m.empty()) {
    std::uint16_t ch = m.u16();
    c.message_index_offsets[ch] = m.u64();
  }
  c.message_index_length = p.u64();
  c.compression = p.str("chunk index compression");
  c.compressed_size = p.u64();
  c.uncompressed_size = p.u64();
  return c;
}

struct ChunkHeader
{
  std::uint64_t start_time = 0;
  std::uint64_t end_time = 0;
  std::uint64_t uncompressed_size = 0;
  std::uint32_t crc = 0;
  std::string compression;
  std::span<const std::byte> payload;
};

ChunkHeader parse_chunk_header(detail::Parser & p)
{
  ChunkHeader h;
  h.start_time = p.u64();
  h.end_time = p.u64();
  h.uncompressed_size = p.u64();
  h.crc = p.u32();
  h.compression = p.str("chunk compression");
  std::uint64_t at_len = p.absolute();
  std::uint64_t n = p.u64();
  if (n != p.remaining()) {
    p.fail_at(at_len, "chunk records length " + std::to_string(n) + " does not match the " +
      std::to_string(p.remaining()) + " bytes in the record");
  }
  h.payload = p.take(n);
  return h;
}

// Decompresses (if needed) and CRC-checks a chunk; returns its records.
std::span<const std::byte> chunk_records(
  const ChunkHeader & h, const std::string & name, std::uint64_t chunk_offset,
  const McapReaderOptions & options, std::vector<std::byte> * storage)
{
  const std::string where = name + ": chunk at offset " + std::to_string(chunk_offset);
  if (h.uncompressed_size > options.max_chunk_size) {
    throw BagError(where + ": declared uncompressed size " + std::to_string(h.uncompressed_size) +
            " exceeds the limit of " + std::to_string(options.max_chunk_size) + " bytes");
  }
  std::span<const std::byte> records;
  if (h.compression.empty()) {
    if (h.uncompressed_size != h.payload.size()) {
      throw BagError(where + ": uncompressed chunk declares " +
              std::to_string(h.uncompressed_size) + " bytes but holds " +
              std::to_string(h.payload.size()));
    }
    records = h.payload;
  } else {
    detail::decompress(h.compression, h.payload, h.uncompressed_size, storage, where);
    records = {storage->data(), storage->size()};
  }
  if (options.verify_crcs && h.crc != 0) {
    std::uint32_t crc = detail::crc32_update(0, records.data(), records.size());
    if (crc != h.crc) {
      throw BagError(where + ": chunk CRC mismatch (computed " + std::to_string(crc) +
              ", stored " + std::to_string(h.crc) + ")");
    }
  }
  return records;
}

// Calls f(opcode, content parser, record start) for each record; checks every length.
template<typename F>
void for_each_record(
  std::span<const std::byte> data, const std::string & name, std::uint64_t base, F && f)
{
  detail::Parser p(data, &name, base);
  while (!p.empty()) {
    std::uint64_t start = p.absolute();
    if (p.remaining() < 9) {p.fail("truncated record header");}
    std::uint8_t op = p.u8();
    std::uint64_t len = p.u64();
    if (len > p.remaining()) {
      p.fail_at(start, "record (opcode " + std::to_string(op) + ") length " +
        std::to_string(len) + " exceeds the " + std::to_string(p.remaining()) + " bytes left");
    }
    detail::Parser content(p.take(len), &name, start + 9);
    f(op, content, start);
  }
}

}  // namespace

// ================================================================ McapReader::Impl
struct McapReader::Impl
{
  std::string name;
  McapReaderOptions options;
  std::unique_ptr<ByteSource> src;
  McapSummary summary;
  std::unordered_map<std::uint16_t, std::size_t> channel_pos;
  std::unordered_map<std::uint16_t, std::size_t> schema_pos;

  void read(std::uint64_t offset, std::uint64_t n, std::vector<std::byte> * out) const
  {
    if (offset > src->size() || n > src->size() - offset) {
      throw BagError(at(name, offset) + ": need " + std::to_string(n) +
              " bytes but the file has " + std::to_string(src->size()) + " bytes in all");
    }
    out->resize(n);
    src->read(offset, n, out->data());
  }

  void load();
  bool try_summary(std::string * why);
  void scan(McapSummary * out, bool recover, bool check_data_crc, const McapReaderOptions & opts) const;
  void index_ids();
};

namespace
{

void add_schema(McapSummary * s, Schema schema, const std::string & name, std::uint64_t offset)
{
  if (schema.id == 0) {throw BagError(at(name, offset) + ": schema id 0 is reserved");}
  for (const auto & e : s->schemas) {
    if (e.id == schema.id) {
      if (e.name != schema.name || e.encoding != schema.encoding || e.data != schema.data) {
        throw BagError(at(name, offset) + ": schema id " + std::to_string(schema.id) +
                " redefined differently");
      }
      return;
    }
  }
  s->schemas.push_back(std::move(schema));
}

void add_channel(McapSummary * s, Channel channel, const std::string & name, std::uint64_t offset)
{
  for (const auto & e : s->channels) {
    if (e.id == channel.id) {
      if (e.topic != channel.topic || e.schema_id != channel.schema_id ||
        e.message_encoding != channel.message_encoding || e.metadata != channel.metadata)
      {
        throw BagError(at(name, offset) + ": channel id " + std::to_string(channel.id) +
                " redefined differently");
      }
      return;
    }
  }
  s->channels.push_back(std::move(channel));
}

void count_message(
  McapSummary * s, std::uint16_t channel, std::uint64_t log_time)
{
  auto & st = s->statistics;
  if (st.message_count == 0) {
    st.message_start_time = log_time;
    st.message_end_time = log_time;
  } else {
    st.message_start_time = std::min(st.message_start_time, log_time);
    st.message_end_time = std::max(st.message_end_time, log_time);
  }
  ++st.message_count;
  ++st.channel_message_counts[channel];
}

bool has_channel(const McapSummary & s, std::uint16_t id)
{
  return std::any_of(s.channels.begin(), s.channels.end(), [&](const Channel & c) {
             return c.id == id;
           });
}

}  // namespace

void McapReader::Impl::scan(
  McapSummary * out, bool recover, bool check_data_crc, const McapReaderOptions & opts) const
{
  McapSummary & s = *out;
  s = McapSummary{};
  const std::uint64_t size = src->size();
  s.file_size = size;
  std::vector<std::byte> buf;
  std::vector<std::byte> storage;
  if (size < 8) {throw BagError(name + ": file is " + std::to_string(size) +
            " bytes, too short for the MCAP magic");}
  read(0, 8, &buf);
  if (std::memcmp(buf.data(), kMcapMagic, 8) != 0) {
    throw BagError(at(name, 0) + ": not an MCAP file (bad magic)");
  }
  std::uint32_t crc = check_data_crc ? detail::crc32_update(0, buf.data(), 8) : 0;
  std::uint64_t pos = 8;
  bool first = true;
  bool clean_end = false;
  s.valid_end = pos;
  while (true) {
    try {
      if (pos == size) {
        throw BagError(at(name, pos) +
                ": file ends without Data End/Footer (truncated; `mantis-bag reindex` recovers it)");
      }
      if (size - pos < 9) {throw BagError(at(name, pos) + ": truncated record header");}
      read(pos, 9, &buf);
      std::uint8_t op = static_cast<std::uint8_t>(buf[0]);
      std::uint64_t len;
      std::memcpy(&len, buf.data() + 1, 8);
      if (len > size - pos - 9) {
        throw BagError(at(name, pos) + ": record (opcode " + std::to_string(op) + ") length " +
                std::to_string(len) + " runs past the end of the file (" +
                std::to_string(size - pos - 9) + " bytes left)");
      }
      if (first && op != opcode::kHeader) {
        throw BagError(at(name, pos) + ": first record is opcode " + std::to_string(op) +
                ", expected Header");
      }
      if (op == opcode::kChunk && len > opts.max_chunk_size + kChunkHeaderSlack) {
        throw BagError(at(name, pos) + ": chunk record of " + std::to_string(len) +
                " bytes exceeds the limit of " + std::to_string(opts.max_chunk_size) + " bytes");
      }
      if (check_data_crc && op != opcode::kDataEnd) {
        crc = detail::crc32_update(crc, buf.data(), 9);
      }
      // Large records nobody needs the content of are checksummed in slices.
      const bool skip_content = op == opcode::kAttachment || op == opcode::kMessageIndex ||
        op > opcode::kDataEnd || op == 0;
      if (skip_content) {
        std::uint64_t done = 0;
        while (done < len && check_data_crc) {
          std::uint64_t n = std::min<std::uint64_t>(len - done, 16u << 20);
          read(pos + 9 + done, n, &buf);
          crc = detail::crc32_update(crc, buf.data(), n);
          done += n;
        }
        if (op == opcode::kAttachment) {++s.statistics.attachment_count;}
        pos += 9 + len;
        s.valid_end = pos;
        continue;
      }
      if (op != opcode::kChunk && op != opcode::kMessage && len > kMaxSmallRecord) {
        throw BagError(at(name, pos) + ": record (opcode " + std::to_string(op) + ") of " +
                std::to_string(len) + " bytes exceeds the limit of " +
                std::to_string(kMaxSmallRecord) + " bytes");
      }
      if (op == opcode::kMessage && len > opts.max_chunk_size) {
        throw BagError(at(name, pos) + ": message record of " + std::to_string(len) +
                " bytes exceeds the limit");
      }
      read(pos + 9, len, &buf);
      if (check_data_crc && op != opcode::kDataEnd) {
        crc = detail::crc32_update(crc, buf.data(), buf.size());
      }
      detail::Parser p({buf.data(), buf.size()}, &name, pos + 9);
      switch (op) {
        case opcode::kHeader:
          if (!first) {throw BagError(at(name, pos) + ": second Header record");}
          s.header.profile = p.str("header profile");
          s.header.library = p.str("header library");
          break;
        case opcode::kSchema:
          add_schema(&s, parse_schema(p), name, pos);
          break;
        case opcode::kChannel: {
            Channel c = parse_channel(p);
            add_channel(&s, std::move(c), name, pos);
            break;
          }
        case opcode::kMessage: {
            if (len < kMessageFixed) {throw BagError(at(name, pos) + ": message record too short");}
            std::uint16_t ch = p.u16();
            p.u32();
            std::uint64_t t = p.u64();
            if (!has_channel(s, ch)) {
              throw BagError(at(name, pos) + ": message on unknown channel id " +
                      std::to_string(ch));
            }
            count_message(&s, ch, t);
            ChunkRef r;
            r.kind = ChunkRef::Kind::kLooseMessage;
            r.offset = pos;
            r.length = 9 + len;
            r.start_time = t;
            r.end_time = t;
            r.channels = {ch};
            s.chunks.push_back(std::move(r));
            break;
          }
        case opcode::kChunk: {
            ChunkHeader h = parse_chunk_header(p);
            auto records = chunk_records(h, name, pos, opts, &storage);
            const std::string inner = name + " (chunk at offset " + std::to_string(pos) +
              ", uncompressed)";
            // Parse into a copy first so a bad chunk leaves the summary untouched.
            McapSummary chunk_ids;   // schemas/channels known after this chunk
            chunk_ids.schemas = s.schemas;
            chunk_ids.channels = s.channels;
            std::vector<std::pair<std::uint16_t, std::uint64_t>> msgs;
            for_each_record(records, inner, 0,
              [&](std::uint8_t rop, detail::Parser & rp, std::uint64_t rpos) {
                switch (rop) {
                  case opcode::kSchema: add_schema(&chunk_ids, parse_schema(rp), inner, rpos); break;
                  case opcode::kChannel: add_channel(&chunk_ids, parse_channel(rp), inner, rpos);
                    break;
                  case opcode::kMessage: {
                      if (rp.remaining() < kMessageFixed) {
                        throw BagError(at(inner, rpos) + ": message record too short");
                      }
                      std::uint16_t ch = rp.u16();
                      rp.u32();
                      std::uint64_t t = rp.u64();
                      if (!has_channel(chunk_ids, ch)) {
                        throw BagError(at(inner, rpos) + ": message on unknown channel id " +
                                std::to_string(ch));
                      }
                      msgs.emplace_back(ch, t);
                      break;
                    }
                  default:
                    if (rop < opcode::kSchema || rop > opcode::kMessage) {
                      if (rop <= opcode::kDataEnd) {
                        throw BagError(at(inner, rpos) + ": opcode " + std::to_string(rop) +
                                " is not allowed inside a chunk");
                      }
                    }
                    break;
                }
              });
            s.schemas = std::move(chunk_ids.schemas);
            s.channels = std::move(chunk_ids.channels);
            ChunkRef r;
            r.kind = ChunkRef::Kind::kChunk;
            r.offset = pos;
            r.length = 9 + len;
            r.start_time = h.start_time;
            r.end_time = h.end_time;
            r.compression = h.compression;
            r.compressed_size = h.payload.size();
            r.uncompressed_size = h.uncompressed_size;
            for (const auto & [ch, t] : msgs) {
              count_message(&s, ch, t);
              if (std::find(r.channels.begin(), r.channels.end(), ch) == r.channels.end()) {
                r.channels.push_back(ch);
              }
            }
            if (msgs.empty()) {r.start_time = r.end_time = 0;}
            s.chunks.push_back(std::move(r));
            ++s.statistics.chunk_count;
            break;
          }
        case opcode::kMetadata: {
            MetadataIndex mi;
            mi.offset = pos;
            mi.length = 9 + len;
            mi.name = p.str("metadata name");
            p.string_map("metadata");
            s.metadata_indexes.push_back(std::move(mi));
            ++s.statistics.metadata_count;
            break;
          }
        case opcode::kDataEnd: {
            std::uint32_t stored = p.u32();
            s.data_section_crc = stored;
            if (check_data_crc && !recover && stored != 0 && stored != crc) {
              throw BagError(at(name, pos) + ": data section CRC mismatch (computed " +
                      std::to_string(crc) + ", stored " + std::to_string(stored) + ")");
            }
            clean_end = true;
            break;
          }
        case opcode::kFooter:
          clean_end = true;
          break;
        default:   // index and summary records met in the data section carry nothing we need
          break;
      }
      first = false;
      const std::uint64_t record_start = pos;
      pos += 9 + len;
      s.valid_end = pos;
      if (clean_end) {
        if (!recover) {
          // The rest must be well-formed records ending with a Footer and the magic.
          std::uint64_t q = (op == opcode::kFooter) ? record_start : pos;
          while (op != opcode::kFooter) {
            if (size - q < 9) {throw BagError(at(name, q) + ": truncated summary record");}
            read(q, 9, &buf);
            op = static_cast<std::uint8_t>(buf[0]);
            std::memcpy(&len, buf.data() + 1, 8);
            if (len > size - q - 9) {
              throw BagError(at(name, q) + ": summary record length runs past the end");
            }
            if (op == opcode::kFooter) {break;}
            q += 9 + len;
          }
          if (len != kFooterRecordSize - 9) {throw BagError(at(name, q) + ": bad Footer length");}
          std::uint64_t magic_at = q + kFooterRecordSize;
          if (size - magic_at != 8) {
            throw BagError(at(name, magic_at) + ": expected the closing magic and end of file");
          }
          read(magic_at, 8, &buf);
          if (std::memcmp(buf.data(), kMcapMagic, 8) != 0) {
            throw BagError(at(name, magic_at) + ": bad closing magic");
          }
        }
        break;
      }
    } catch (const BagError & e) {
      if (!recover || first) {throw;}
      s.stop_reason = e.what();
      break;
    }
  }
  s.statistics.schema_count = static_cast<std::uint16_t>(s.schemas.size());
  s.statistics.channel_count = static_cast<std::uint32_t>(s.channels.size());
  s.has_statistics = true;
  s.from_summary = false;
}

bool McapReader::Impl::try_summary(std::string * why)
{
  const std::uint64_t size = src->size();
  if (size < 8 + 9 + kFooterRecordSize + 8) {
    *why = "file too short for a footer";
    return false;
  }
  std::vector<std::byte> buf;
  const std::uint64_t footer_off = size - 8 - kFooterRecordSize;
  read(footer_off, kFooterRecordSize + 8, &buf);
  if (std::memcmp(buf.data() + kFooterRecordSize, kMcapMagic, 8) != 0) {
    *why = "no closing magic (file truncated?)";
    return false;
  }
  detail::Parser fp({buf.data(), buf.size()}, &name, footer_off);
  if (fp.u8() != opcode::kFooter || fp.u64() != kFooterRecordSize - 9) {
    *why = "no Footer record before the closing magic";
    return false;
  }
  const std::uint64_t summary_start = fp.u64();
  const std::uint64_t summary_offset_start = fp.u64();
  const std::uint32_t summary_crc = fp.u32();
  if (summary_start == 0) {
    *why = "the file has no summary section";
    return false;
  }
  if (summary_start < 8 + 9 || summary_start > footer_off) {
    *why = at(name, footer_off) + ": footer summary_start " + std::to_string(summary_start) +
      " is outside the file";
    return false;
  }
  if (summary_offset_start != 0 &&
    (summary_offset_start < summary_start || summary_offset_start > footer_off))
  {
    *why = at(name, footer_off) + ": footer summary_offset_start is outside the summary";
    return false;
  }
  std::vector<std::byte> sum;
  read(summary_start, footer_off + 1 + 8 + 8 + 8 - summary_start, &sum);
  if (options.verify_crcs && summary_crc != 0) {
    std::uint32_t crc = detail::crc32_update(0, sum.data(), sum.size());
    if (crc != summary_crc) {
      *why = at(name, summary_start) + ": summary CRC mismatch (computed " + std::to_string(crc) +
        ", stored " + std::to_string(summary_crc) + ")";
      return false;
    }
  }
  McapSummary s;
  s.file_size = size;
  s.valid_end = size;
  std::vector<ChunkIndex> chunk_indexes;
  try {
    std::span<const std::byte> records(sum.data(), footer_off - summary_start);
    for_each_record(records, name, summary_start,
      [&](std::uint8_t op, detail::Parser & p, std::uint64_t pos) {
        switch (op) {
          case opcode::kSchema: add_schema(&s, parse_schema(p), name, pos); break;
          case opcode::kChannel: add_channel(&s, parse_channel(p), name, pos); break;
          case opcode::kStatistics:
            if (s.has_statistics) {throw BagError(at(name, pos) + ": duplicate Statistics");}
            s.statistics = parse_statistics(p);
            s.has_statistics = true;
            break;
          case opcode::kChunkIndex: chunk_indexes.push_back(parse_chunk_index(p)); break;
          case opcode::kMetadataIndex: {
              MetadataIndex mi;
              mi.offset = p.u64();
              mi.length = p.u64();
              mi.name = p.str("metadata index name");
              if (mi.offset < 8 || mi.offset > summary_start || mi.length < 9 ||
                mi.length > summary_start - mi.offset || mi.length > kMaxSmallRecord)
              {
                throw BagError(at(name, pos) + ": metadata index points outside the data section");
              }
              s.metadata_indexes.push_back(std::move(mi));
              break;
            }
          case opcode::kAttachmentIndex:
          case opcode::kSummaryOffset:
            break;
          case opcode::kHeader: case opcode::kFooter: case opcode::kMessage: case opcode::kChunk:
          case opcode::kMessageIndex: case opcode::kAttachment: case opcode::kMetadata:
          case opcode::kDataEnd:
            throw BagError(at(name, pos) + ": opcode " + std::to_string(op) +
                    " is not allowed in the summary section");
          default:
            break;
        }
      });
    // Header (the first record) and Data End (just before the summary).
    std::vector<std::byte> hb;
    read(8, 9, &hb);
    std::uint64_t hlen;
    std::memcpy(&hlen, hb.data() + 1, 8);
    if (static_cast<std::uint8_t>(hb[0]) != opcode::kHeader || hlen > summary_start - 17) {
      throw BagError(at(name, 8) + ": first record is not a valid Header");
    }
    read(17, hlen, &hb);
    detail::Parser hp({hb.data(), hb.size()}, &name, 17);
    s.header.profile = hp.str("header profile");
    s.header.library = hp.str("header library");
    if (summary_start >= 17 + hlen + 13) {
      read(summary_start - 13, 13, &hb);
      std::uint64_t dlen;
      std::memcpy(&dlen, hb.data() + 1, 8);
      if (static_cast<std::uint8_t>(hb[0]) == opcode::kDataEnd && dlen == 4) {
        std::memcpy(&s.data_section_crc, hb.data() + 9, 4);
      }
    }
  } catch (const BagError & e) {
    *why = e.what();
    return false;
  }
  for (const auto & ci : chunk_indexes) {
    if (ci.chunk_start_offset < 8 + 9 || ci.chunk_start_offset > summary_start ||
      ci.chunk_length < 9 || ci.chunk_length > summary_start - ci.chunk_start_offset ||
      ci.chunk_length > options.max_chunk_size + kChunkHeaderSlack)
    {
      *why = name + ": chunk index points outside the data section (chunk offset " +
        std::to_string(ci.chunk_start_offset) + ", length " + std::to_string(ci.chunk_length) + ")";
      return false;
    }
    ChunkRef r;
    r.kind = ChunkRef::Kind::kChunk;
    r.offset = ci.chunk_start_offset;
    r.length = ci.chunk_length;
    r.start_time = ci.message_start_time;
    r.end_time = ci.message_end_time;
    r.compression = ci.compression;
    r.compressed_size = ci.compressed_size;
    r.uncompressed_size = ci.uncompressed_size;
    for (const auto & [ch, off] : ci.message_index_offsets) {r.channels.push_back(ch);}
    s.chunks.push_back(std::move(r));
  }
  std::sort(s.chunks.begin(), s.chunks.end(), [](const ChunkRef & a, const ChunkRef & b) {
      return a.offset < b.offset;
    });
  if (s.has_statistics && s.statistics.message_count > 0 && s.chunks.empty()) {
    *why = "the summary indexes no chunks (messages outside chunks need a scan)";
    return false;
  }
  if (!s.chunks.empty() && s.channels.empty()) {
    *why = "the summary lists no channels";
    return false;
  }
  if (!s.has_statistics) {
    *why = "the summary has no Statistics record";
    return false;
  }
  s.from_summary = true;
  summary = std::move(s);
  return true;
}

void McapReader::Impl::index_ids()
{
  channel_pos.clear();
  schema_pos.clear();
  for (std::size_t i = 0; i < summary.channels.size(); ++i) {
    channel_pos[summary.channels[i].id] = i;
  }
  for (std::size_t i = 0; i < summary.schemas.size(); ++i) {
    schema_pos[summary.schemas[i].id] = i;
  }
}

void McapReader::Impl::load()
{
  if (options.recover) {
    scan(&summary, true, false, options);
    index_ids();
    return;
  }
  std::string why;
  if (!try_summary(&why)) {
    McapSummary s;
    scan(&s, false, options.verify_crcs, options);
    s.valid_end = s.file_size;
    s.warnings.push_back("summary not used (" + why + "); the file was scanned");
    summary = std::move(s);
  }
  index_ids();
}

// ================================================================ McapReader
McapReader::McapReader()
: impl_(std::make_unique<Impl>()) {}
McapReader::~McapReader() = default;
McapReader::McapReader(McapReader &&) noexcept = default;
McapReader & McapReader::operator=(McapReader &&) noexcept = default;

void McapReader::open(const std::filesystem::path & path, const McapReaderOptions & options)
{
  auto next = std::make_unique<Impl>();
  next->name = path.string();
  next->options = options;
  next->src = std::make_unique<FileSource>(path);
  next->load();
  impl_ = std::move(next);
}

void McapReader::open_memory(
  std::span<const std::byte> bytes, const std::string & name, const McapReaderOptions & options)
{
  auto next = std::make_unique<Impl>();
  next->name = name;
  next->options = options;
  next->src = std::make_unique<MemorySource>(bytes);
  next->load();
  impl_ = std::move(next);
}

const McapSummary & McapReader::summary() const {return impl_->summary;}
const std::string & McapReader::name() const {return impl_->name;}
const McapReaderOptions & McapReader::options() const {return impl_->options;}

const Channel * McapReader::channel(std::uint16_t id) const
{
  auto it = impl_->channel_pos.find(id);
  return it == impl_->channel_pos.end() ? nullptr : &impl_->summary.channels[it->second];
}

const Schema * McapReader::schema(std::uint16_t id) const
{
  auto it = impl_->schema_pos.find(id);
  return it == impl_->schema_pos.end() ? nullptr : &impl_->summary.schemas[it->second];
}

void McapReader::read_bytes(
  std::uint64_t offset, std::uint64_t length, std::vector<std::byte> * out) const
{
  if (!impl_->src) {throw BagError("McapReader: not open");}
  impl_->read(offset, length, out);
}

std::vector<std::map<std::string, std::string>> McapReader::read_metadata(
  const std::string & name) const
{
  std::vector<std::map<std::string, std::string>> result;
  std::vector<std::byte> buf;
  for (const auto & mi : impl_->summary.metadata_indexes) {
    if (mi.name != name) {continue;}
    impl_->read(mi.offset, mi.length, &buf);
    detail::Parser p({buf.data(), buf.size()}, &impl_->name, mi.offset);
    if (p.u8() != opcode::kMetadata) {p.fail_at(mi.offset, "metadata index does not point at a Metadata record");}
    std::uint64_t len = p.u64();
    if (len != p.remaining()) {p.fail_at(mi.offset, "metadata record length does not match its index");}
    if (p.str("metadata name") != name) {p.fail_at(mi.offset, "metadata record name does not match its index");}
    result.push_back(p.string_map("metadata"));
  }
  return result;
}

void McapReader::verify() const
{
  if (!impl_->src) {throw BagError("McapReader: not open");}
  McapSummary full;
  McapReaderOptions strict = impl_->options;
  strict.verify_crcs = true;
  impl_->scan(&full, false, true, strict);
  const auto & s = impl_->summary;
  if (!s.from_summary) {return;}
  const auto & a = s.statistics;
  const auto & b = full.statistics;
  if (a.message_count != b.message_count || a.channel_message_counts != b.channel_message_counts) {
    throw BagError(impl_->name + ": summary Statistics (" + std::to_string(a.message_count) +
            " messages) disagree with the data section (" + std::to_string(b.message_count) + ")");
  }
  if (a.message_count > 0 &&
    (a.message_start_time != b.message_start_time || a.message_end_time != b.message_end_time))
  {
    throw BagError(impl_->name + ": summary Statistics time range disagrees with the messages");
  }
  std::vector<std::uint64_t> x, y;
  for (const auto & c : s.chunks) {x.push_back(c.offset);}
  for (const auto & c : full.chunks) {
    if (c.kind == ChunkRef::Kind::kChunk) {y.push_back(c.offset);}
  }
  if (x != y) {
    throw BagError(impl_->name + ": summary Chunk Indexes (" + std::to_string(x.size()) +
            ") disagree with the chunks in the file (" + std::to_string(y.size()) + ")");
  }
  for (std::size_t i = 0; i < s.chunks.size(); ++i) {
    const auto & c = s.chunks[i];
    const auto & f = full.chunks[i];
    if (c.length != f.length || c.compression != f.compression ||
      c.uncompressed_size != f.uncompressed_size || c.compressed_size != f.compressed_size ||
      (f.start_time != 0 && (c.start_time != f.start_time || c.end_time != f.end_time)))
    {
      throw BagError(at(impl_->name, c.offset) + ": chunk index disagrees with the chunk");
    }
  }
}

void McapReader::read_chunk(
  const ChunkRef & ref, std::vector<std::byte> * record, ChunkRecordInfo * info) const
{
  const std::string & name = impl_->name;
  if (ref.kind != ChunkRef::Kind::kChunk) {
    throw BagError(at(name, ref.offset) + ": read_chunk called on a message outside chunks");
  }
  impl_->read(ref.offset, ref.length, record);
  detail::Parser p({record->data(), record->size()}, &name, ref.offset);
  if (p.u8() != opcode::kChunk) {p.fail_at(ref.offset, "expected a Chunk record");}
  if (p.u64() != p.remaining()) {p.fail_at(ref.offset, "chunk record length mismatch");}
  ChunkHeader h = parse_chunk_header(p);
  std::vector<std::byte> storage;
  auto records = chunk_records(h, name, ref.offset, impl_->options, &storage);
  *info = ChunkRecordInfo{};
  info->message_start_time = h.start_time;
  info->message_end_time = h.end_time;
  info->compression = h.compression;
  info->compressed_size = h.payload.size();
  info->uncompressed_size = h.uncompressed_size;
  const std::string inner = name + " (chunk at offset " + std::to_string(ref.offset) +
    ", uncompressed)";
  for_each_record(records, inner, 0,
    [&](std::uint8_t op, detail::Parser & rp, std::uint64_t rpos) {
      if (op != opcode::kMessage) {return;}
      if (rp.remaining() < kMessageFixed) {throw BagError(at(inner, rpos) + ": message too short");}
      std::uint16_t ch = rp.u16();
      rp.u32();
      info->messages.push_back({ch, rp.u64(), rpos});
    });
}

MessageCursor McapReader::messages(const ReadOptions & options) const
{
  return MessageCursor({this}, options);
}

// ================================================================ MessageCursor
namespace
{

struct Entry
{
  std::uint64_t log_time;
  std::uint64_t offset;   // of the message record within `records`
};

struct LoadedChunk
{
  std::size_t reader = 0;
  std::size_t order = 0;          // position among all pending chunks (tie-break)
  std::vector<std::byte> raw;     // record bytes as read from the file
  std::vector<std::byte> storage; // decompressed records
  std::span<const std::byte> records;
  std::vector<Entry> entries;
  std::size_t pos = 0;
};

struct PendingChunk
{
  std::size_t reader;
  const ChunkRef * ref;
};

}  // namespace

struct MessageCursor::Impl
{
  std::vector<const McapReader *> readers;
  ReadOptions options;
  std::vector<std::unordered_set<std::uint16_t>> selected;  // per reader; empty set = none
  bool all_topics = true;
  std::vector<PendingChunk> pending;
  std::size_t next_pending = 0;
  std::vector<std::unique_ptr<LoadedChunk>> pool;
  struct Cmp
  {
    bool operator()(const LoadedChunk * a, const LoadedChunk * b) const
    {
      const Entry & x = a->entries[a->pos];
      const Entry & y = b->entries[b->pos];
      if (x.log_time != y.log_time) {return x.log_time > y.log_time;}
      if (a->order != b->order) {return a->order > b->order;}
      return x.offset > y.offset;
    }
  };
  std::priority_queue<LoadedChunk *, std::vector<LoadedChunk *>, Cmp> heap;
  std::vector<std::unique_ptr<LoadedChunk>> active;
  LoadedChunk * current = nullptr;   // popped, to be advanced on the next call
  std::string error;

  bool wanted(std::size_t reader, std::uint16_t channel) const
  {
    return all_topics || selected[reader].count(channel) > 0;
  }
  void load(std::size_t order);
  void release(LoadedChunk * c);
};

void MessageCursor::Impl::release(LoadedChunk * c)
{
  for (auto it = active.begin(); it != active.end(); ++it) {
    if (it->get() == c) {
      pool.push_back(std::move(*it));
      active.erase(it);
      return;
    }
  }
}

void MessageCursor::Impl::load(std::size_t order)
{
  const PendingChunk & pc = pending[order];
  const McapReader & r = *readers[pc.reader];
  const ChunkRef & ref = *pc.ref;
  std::unique_ptr<LoadedChunk> c;
  if (!pool.empty()) {
    c = std::move(pool.back());
    pool.pop_back();
  } else {
    c = std::make_unique<LoadedChunk>();
  }
  c->reader = pc.reader;
  c->order = order;
  c->entries.clear();
  c->pos = 0;
  r.read_bytes(ref.offset, ref.length, &c->raw);
  const std::string & name = r.name();
  detail::Parser p({c->raw.data(), c->raw.size()}, &name, ref.offset);
  const std::uint8_t op = p.u8();
  const std::uint64_t len = p.u64();
  if (len != p.remaining()) {
    p.fail_at(ref.offset, "record length does not match its index (" + std::to_string(len) +
      " vs " + std::to_string(p.remaining()) + ")");
  }
  std::string inner = name;
  if (ref.kind == ChunkRef::Kind::kLooseMessage) {
    if (op != opcode::kMessage) {p.fail_at(ref.offset, "expected a Message record");}
    c->records = {c->raw.data(), c->raw.size()};
  } else {
    if (op != opcode::kChunk) {p.fail_at(ref.offset, "chunk index does not point at a Chunk record");}
    ChunkHeader h = parse_chunk_header(p);
    c->records = chunk_records(h, name, ref.offset, r.options(), &c->storage);
    inner = name + " (chunk at offset " + std::to_string(ref.offset) + ", uncompressed)";
  }
  for_each_record(c->records, inner, 0,
    [&](std::uint8_t rop, detail::Parser & rp, std::uint64_t rpos) {
      if (rop != opcode::kMessage) {return;}
      if (rp.remaining() < kMessageFixed) {throw BagError(at(inner, rpos) + ": message too short");}
      std::uint16_t ch = rp.u16();
      rp.u32();
      std::uint64_t t = rp.u64();
      if (r.channel(ch) == nullptr) {
        throw BagError(at(inner, rpos) + ": message on unknown channel id " + std::to_string(ch));
      }
      if (!wanted(pc.reader, ch) || t < options.start_time || t > options.end_time) {return;}
      c->entries.push_back({t, rpos});
    });
  if (c->entries.empty()) {
    pool.push_back(std::move(c));
    return;
  }
  std::stable_sort(c->entries.begin(), c->entries.end(), [](const Entry & a, const Entry & b) {
      return a.log_time < b.log_time;
    });
  heap.push(c.get());
  active.push_back(std::move(c));
}

MessageCursor::MessageCursor(std::vector<const McapReader *> readers, const ReadOptions & options)
: impl_(std::make_unique<Impl>())
{
  auto & d = *impl_;
  d.readers = std::move(readers);
  d.options = options;
  d.all_topics = options.topics.empty();
  d.selected.resize(d.readers.size());
  for (std::size_t i = 0; i < d.readers.size(); ++i) {
    for (const auto & c : d.readers[i]->summary().channels) {
      if (std::find(options.topics.begin(), options.topics.end(), c.topic) != options.topics.end()) {
        d.selected[i].insert(c.id);
      }
    }
    for (const auto & ref : d.readers[i]->summary().chunks) {
      if (ref.end_time < options.start_time || ref.start_time > options.end_time) {
        // Chunks without messages have start=end=0 and are skipped by any window.
        if (!(ref.start_time == 0 && ref.end_time == 0 && options.start_time == 0)) {continue;}
      }
      if (!d.all_topics && !ref.channels.empty() &&
        std::none_of(ref.channels.begin(), ref.channels.end(), [&](std::uint16_t ch) {
          return d.selected[i].count(ch) > 0;
        }))
      {
        continue;
      }
      d.pending.push_back({i, &ref});
    }
  }
  std::stable_sort(d.pending.begin(), d.pending.end(),
    [](const PendingChunk & a, const PendingChunk & b) {
      return a.ref->start_time < b.ref->start_time;
    });
}

MessageCursor::~MessageCursor() = default;
MessageCursor::MessageCursor(MessageCursor &&) noexcept = default;
MessageCursor & MessageCursor::operator=(MessageCursor &&) noexcept = default;

Status MessageCursor::next(MessageView * out)
{
  auto & d = *impl_;
  if (!d.error.empty()) {return {Status::Code::kCorrupt, d.error};}
  try {
    if (d.current != nullptr) {
      LoadedChunk * c = d.current;
      d.current = nullptr;
      if (++c->pos < c->entries.size()) {
        d.heap.push(c);
      } else {
        d.release(c);
      }
    }
    while (d.next_pending < d.pending.size() &&
      (d.heap.empty() ||
      d.pending[d.next_pending].ref->start_time <= d.heap.top()->entries[d.heap.top()->pos].log_time))
    {
      d.load(d.next_pending++);
    }
    if (d.heap.empty()) {return {Status::Code::kEndOfData, "end of messages"};}
    LoadedChunk * c = d.heap.top();
    d.heap.pop();
    d.current = c;
    const Entry & e = c->entries[c->pos];
    const McapReader & r = *d.readers[c->reader];
    const std::byte * p = c->records.data() + e.offset;
    std::uint64_t len;
    std::memcpy(&len, p + 1, 8);
    std::uint16_t ch;
    std::memcpy(&ch, p + 9, 2);
    out->channel = r.channel(ch);
    out->schema = r.schema(out->channel->schema_id);
    std::memcpy(&out->sequence, p + 11, 4);
    out->log_time = e.log_time;
    std::memcpy(&out->publish_time, p + 23, 8);
    out->data = {p + 9 + kMessageFixed, static_cast<std::size_t>(len - kMessageFixed)};
    out->file_index = c->reader;
    return Status::ok();
  } catch (const BagError & e) {
    d.error = e.what();
    return {Status::Code::kCorrupt, d.error};
  }
}

}  // namespace mantis_bag
