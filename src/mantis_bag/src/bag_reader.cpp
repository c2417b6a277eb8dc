#include "mantis_bag/bag_reader.hpp"

#include <algorithm>
#include <cinttypes>
#include <cstdio>
#include <cstring>
#include <ctime>
#include <set>
#include <sstream>
#include <stdexcept>
#include <unordered_map>

#include "bag_internal.hpp"
#include "mantis_bag/mcap_writer.hpp"

namespace mantis_bag
{

namespace detail
{

std::vector<std::filesystem::path> list_mcap_files(const std::filesystem::path & dir)
{
  std::vector<std::pair<long long, std::filesystem::path>> found;
  std::error_code ec;
  for (const auto & e : std::filesystem::directory_iterator(dir, ec)) {
    if (!e.is_regular_file() || e.path().extension() != ".mcap") {continue;}
    const std::string stem = e.path().stem().string();
    long long n = -1;
    auto us = stem.rfind('_');
    if (us != std::string::npos && us + 1 < stem.size() &&
      std::all_of(stem.begin() + static_cast<long>(us) + 1, stem.end(), ::isdigit))
    {
      n = std::stoll(stem.substr(us + 1));
    }
    found.emplace_back(n, e.path());
  }
  if (ec) {throw BagError(dir.string() + ": cannot list directory: " + ec.message());}
  std::sort(found.begin(), found.end());
  std::vector<std::filesystem::path> out;
  for (auto & [n, p] : found) {out.push_back(p);}
  return out;
}

BagMetadata derive_metadata(
  const std::vector<const McapReader *> & readers, const std::vector<std::string> & rel_paths,
  std::vector<std::string> * warnings)
{
  BagMetadata m;
  std::unordered_map<std::string, std::size_t> topic_pos;
  std::uint64_t start = UINT64_MAX;
  std::uint64_t end = 0;
  for (std::size_t i = 0; i < readers.size(); ++i) {
    const McapSummary & s = readers[i]->summary();
    for (const auto & c : s.channels) {
      auto it = topic_pos.find(c.topic);
      std::size_t pos;
      if (it == topic_pos.end()) {
        TopicWithMessageCount t;
        t.topic_metadata.name = c.topic;
        const Schema * sc = readers[i]->schema(c.schema_id);
        t.topic_metadata.type = sc ? sc->name : "";
        t.topic_metadata.serialization_format = c.message_encoding;
        auto q = c.metadata.find("offered_qos_profiles");
        if (q != c.metadata.end()) {
          try {
            t.topic_metadata.offered_qos_profiles = qos_profiles_from_yaml(
              q->second, readers[i]->name() + ": channel " + c.topic + " offered_qos_profiles");
          } catch (const std::invalid_argument & e) {
            if (warnings) {warnings->push_back(e.what());}
          }
        }
        auto h = c.metadata.find("topic_type_hash");
        if (h != c.metadata.end()) {t.topic_metadata.type_description_hash = h->second;}
        pos = m.topics_with_message_count.size();
        topic_pos[c.topic] = pos;
        m.topics_with_message_count.push_back(std::move(t));
      } else {
        pos = it->second;
      }
      auto n = s.statistics.channel_message_counts.find(c.id);
      if (n != s.statistics.channel_message_counts.end()) {
        m.topics_with_message_count[pos].message_count += n->second;
      }
    }
    FileInformation f;
    f.path = rel_paths[i];
    f.message_count = s.statistics.message_count;
    if (f.message_count > 0) {
      f.starting_time_ns = s.statistics.message_start_time;
      f.duration_ns = s.statistics.message_end_time - s.statistics.message_start_time;
      start = std::min(start, s.statistics.message_start_time);
      end = std::max(end, s.statistics.message_end_time);
    }
    m.message_count += f.message_count;
    m.relative_file_paths.push_back(f.path);
    m.files.push_back(std::move(f));
  }
  if (m.message_count > 0) {
    m.starting_time_ns = start;
    m.duration_ns = end - start;
  }
  return m;
}

}  // namespace detail

// ================================================================ BagReader
struct BagReader::Impl
{
  BagMetadata metadata;
  std::vector<std::filesystem::path> files;
  std::vector<McapReader> readers;
  std::vector<std::string> warnings;
};

BagReader::BagReader()
: impl_(std::make_unique<Impl>()) {}
BagReader::~BagReader() = default;
BagReader::BagReader(BagReader &&) noexcept = default;
BagReader & BagReader::operator=(BagReader &&) noexcept = default;

void BagReader::open(const std::filesystem::path & uri, const McapReaderOptions & options)
{
  auto next = std::make_unique<Impl>();
  std::error_code ec;
  std::vector<std::string> rel;
  bool have_metadata = false;
  if (std::filesystem::is_directory(uri, ec)) {
    if (std::filesystem::exists(uri / kMetadataFileName, ec)) {
      next->metadata = read_metadata_file(uri);
      if (next->metadata.storage_identifier != "mcap") {
        throw BagError((uri / kMetadataFileName).string() + ": storage_identifier is '" +
                next->metadata.storage_identifier + "', only mcap is supported");
      }
      have_metadata = true;
      for (const auto & p : next->metadata.relative_file_paths) {
        next->files.push_back(uri / p);
        rel.push_back(p);
      }
    } else {
      for (const auto & p : detail::list_mcap_files(uri)) {
        next->files.push_back(p);
        rel.push_back(p.filename().string());
      }
      if (next->files.empty()) {
        throw BagError(uri.string() + ": no metadata.yaml and no .mcap files");
      }
      next->warnings.push_back(uri.string() + ": no metadata.yaml; derived from the .mcap files");
    }
  } else if (std::filesystem::is_regular_file(uri, ec)) {
    next->files.push_back(uri);
    rel.push_back(uri.filename().string());
  } else {
    throw BagError(uri.string() + ": no such bag directory or file");
  }
  for (const auto & f : next->files) {
    McapReader r;
    r.open(f, options);
    next->readers.push_back(std::move(r));
  }
  if (!have_metadata) {
    std::vector<const McapReader *> ptrs;
    for (const auto & r : next->readers) {ptrs.push_back(&r);}
    // A single file written by rosbag2 (or us) carries the bag's metadata; prefer the files'
    // own contents for counts, but keep QoS/hash details when the record has them.
    next->metadata = detail::derive_metadata(ptrs, rel, &next->warnings);
    if (next->readers.size() == 1) {
      auto recs = next->readers[0].read_metadata(kRosbag2MetadataName);
      if (!recs.empty() && recs.back().count(kRosbag2MetadataKey)) {
        try {
          BagMetadata stored = metadata_from_yaml(recs.back().at(kRosbag2MetadataKey),
              next->files[0].string() + ": rosbag2 metadata record");
          next->metadata.ros_distro = stored.ros_distro;
          next->metadata.custom_data = stored.custom_data;
          next->metadata.compression_format = stored.compression_format;
          next->metadata.compression_mode = stored.compression_mode;
        } catch (const std::invalid_argument & e) {
          next->warnings.push_back(e.what());
        }
      }
    }
  }
  impl_ = std::move(next);
}

const BagMetadata & BagReader::metadata() const {return impl_->metadata;}
const std::vector<std::filesystem::path> & BagReader::files() const {return impl_->files;}
const std::vector<McapReader> & BagReader::readers() const {return impl_->readers;}
const std::vector<std::string> & BagReader::warnings() const {return impl_->warnings;}

MessageCursor BagReader::messages(const BagReadOptions & options) const
{
  std::vector<const McapReader *> ptrs;
  std::uint64_t start = UINT64_MAX;
  for (const auto & r : impl_->readers) {
    ptrs.push_back(&r);
    if (r.summary().statistics.message_count > 0) {
      start = std::min(start, r.summary().statistics.message_start_time);
    }
  }
  ReadOptions ro;
  ro.topics = options.topics;
  if (start != UINT64_MAX) {
    ro.start_time = start + options.start_offset_ns < start ? UINT64_MAX :
      start + options.start_offset_ns;
  }
  return MessageCursor(std::move(ptrs), ro);
}

// ================================================================ info
FileReport describe_file(const McapReader & r, const std::filesystem::path & path)
{
  const McapSummary & s = r.summary();
  FileReport f;
  f.path = path;
  f.size_bytes = s.file_size;
  f.message_count = s.statistics.message_count;
  f.start_time = s.statistics.message_start_time;
  f.end_time = s.statistics.message_end_time;
  f.from_summary = s.from_summary;
  f.warnings = s.warnings;
  for (const auto & c : s.chunks) {
    if (c.kind != ChunkRef::Kind::kChunk) {continue;}
    ++f.chunk_count;
    ++f.chunks_by_compression[c.compression.empty() ? "none" : c.compression];
    f.compressed_bytes += c.compressed_size;
    f.uncompressed_bytes += c.uncompressed_size;
  }
  std::uint64_t per_channel = 0;
  for (const auto & [ch, n] : s.statistics.channel_message_counts) {
    if (r.channel(ch) == nullptr) {
      f.warnings.push_back(path.string() + ": statistics count messages on unknown channel " +
        std::to_string(ch));
    }
    per_channel += n;
  }
  if (per_channel != f.message_count) {
    f.warnings.push_back(path.string() + ": statistics per-channel counts (" +
      std::to_string(per_channel) + ") do not add up to the message count (" +
      std::to_string(f.message_count) + ")");
  }
  return f;
}

BagReport describe_bag(const std::filesystem::path & uri, bool verify)
{
  BagReader bag;
  bag.open(uri);
  BagReport rep;
  rep.uri = uri;
  rep.warnings = bag.warnings();
  const BagMetadata & md = bag.metadata();
  rep.storage_identifier = md.storage_identifier;
  std::map<std::string, TopicReport> topics;
  std::vector<std::string> order;
  std::uint64_t start = UINT64_MAX;
  std::uint64_t end = 0;
  for (std::size_t i = 0; i < bag.readers().size(); ++i) {
    const McapReader & r = bag.readers()[i];
    if (verify) {r.verify();}
    const McapSummary & s = r.summary();
    FileReport f = describe_file(r, bag.files()[i]);
    if (f.message_count > 0) {
      start = std::min(start, f.start_time);
      end = std::max(end, f.end_time);
    }
    for (const auto & c : s.channels) {
      auto [it, fresh] = topics.try_emplace(c.topic);
      if (fresh) {
        order.push_back(c.topic);
        it->second.name = c.topic;
        const Schema * sc = r.schema(c.schema_id);
        it->second.type = sc ? sc->name : "";
        it->second.serialization_format = c.message_encoding;
      }
      auto n = s.statistics.channel_message_counts.find(c.id);
      if (n != s.statistics.channel_message_counts.end()) {it->second.message_count += n->second;}
    }
    rep.message_count += f.message_count;
    rep.size_bytes += f.size_bytes;
    for (const auto & w : f.warnings) {rep.warnings.push_back(w);}
    rep.files.push_back(std::move(f));
  }
  if (rep.message_count > 0) {
    rep.start_time = start;
    rep.end_time = end;
  }
  for (const auto & t : order) {rep.topics.push_back(topics[t]);}
  // Does metadata.yaml agree with the files?
  if (md.message_count != rep.message_count) {
    rep.metadata_consistent = false;
    rep.warnings.push_back("metadata lists " + std::to_string(md.message_count) +
      " messages, the files hold " + std::to_string(rep.message_count) +
      " (run `mantis-bag reindex`)");
  }
  for (const auto & t : md.topics_with_message_count) {
    auto it = topics.find(t.topic_metadata.name);
    std::uint64_t have = it == topics.end() ? 0 : it->second.message_count;
    if (have != t.message_count) {
      rep.metadata_consistent = false;
      rep.warnings.push_back("metadata lists " + std::to_string(t.message_count) +
        " messages on " + t.topic_metadata.name + ", the files hold " + std::to_string(have));
    }
  }
  return rep;
}

namespace
{

std::string human_size(std::uint64_t bytes)
{
  const char * units[] = {"B", "KiB", "MiB", "GiB", "TiB"};
  double v = static_cast<double>(bytes);
  int u = 0;
  while (v >= 1024.0 && u < 4) {
    v /= 1024.0;
    ++u;
  }
  char buf[64];
  std::snprintf(buf, sizeof(buf), u == 0 ? "%.0f %s" : "%.1f %s", v, units[u]);
  return buf;
}

constexpr std::uint64_t kNsPerSec = 1000000000;

std::string stamp(std::uint64_t ns)
{
  std::time_t secs = static_cast<std::time_t>(ns / kNsPerSec);
  std::tm tm{};
  gmtime_r(&secs, &tm);
  char buf[96];
  char date[64];
  std::strftime(date, sizeof(date), "%Y-%m-%d %H:%M:%S", &tm);
  std::snprintf(buf, sizeof(buf), "%s.%09" PRIu64 " UTC (%" PRIu64 ")", date,
    ns % kNsPerSec, ns);
  return buf;
}

std::string seconds(std::uint64_t ns)
{
  char buf[64];
  std::snprintf(buf, sizeof(buf), "%" PRIu64 ".%09" PRIu64 "s", ns / kNsPerSec,
    ns % kNsPerSec);
  return buf;
}

}  // namespace

std::string format_report(const BagReport & r)
{
  std::ostringstream o;
  o << "Bag:               " << r.uri.string() << "\n";
  o << "Storage id:        " << r.storage_identifier << "\n";
  o << "Bag size:          " << human_size(r.size_bytes) << "\n";
  o << "Duration:          " << seconds(r.end_time - r.start_time) << "\n";
  o << "Start:             " << (r.message_count ? stamp(r.start_time) : "-") << "\n";
  o << "End:               " << (r.message_count ? stamp(r.end_time) : "-") << "\n";
  o << "Messages:          " << r.message_count << "\n";
  std::map<std::string, std::uint64_t> comp;
  std::uint64_t cb = 0, ub = 0;
  for (const auto & f : r.files) {
    for (const auto & [k, n] : f.chunks_by_compression) {comp[k] += n;}
    cb += f.compressed_bytes;
    ub += f.uncompressed_bytes;
  }
  o << "Chunk compression: ";
  if (comp.empty()) {o << "(no chunks)";}
  bool first = true;
  for (const auto & [k, n] : comp) {
    o << (first ? "" : ", ") << k << " (" << n << " chunks)";
    first = false;
  }
  if (ub > 0) {
    char buf[64];
    std::snprintf(buf, sizeof(buf), ", stored %.1f%% of %s", 100.0 * static_cast<double>(cb) /
      static_cast<double>(ub), human_size(ub).c_str());
    o << buf;
  }
  o << "\n";
  o << "Files:             " << r.files.size() << "\n";
  for (const auto & f : r.files) {
    o << "  " << f.path.filename().string() << "  " << human_size(f.size_bytes) << ", "
      << f.message_count << " messages, " << f.chunk_count << " chunks"
      << (f.from_summary ? "" : ", no summary (scanned)") << "\n";
  }
  o << "Topic information:\n";
  for (const auto & t : r.topics) {
    o << "  Topic: " << t.name << " | Type: " << t.type << " | Count: " << t.message_count
      << " | Serialization Format: " << t.serialization_format << "\n";
  }
  if (!r.warnings.empty()) {
    o << "Warnings:\n";
    for (const auto & w : r.warnings) {o << "  " << w << "\n";}
  }
  return o.str();
}

// ================================================================ reindex
ReindexResult reindex_bag(
  const std::filesystem::path & bag_dir, const std::function<void(const std::string &)> & progress)
{
  auto report = [&](const std::string & line) {
      if (progress) {progress(line);}
    };
  std::error_code ec;
  if (!std::filesystem::is_directory(bag_dir, ec)) {
    throw BagError(bag_dir.string() + ": not a bag directory");
  }
  ReindexResult result;
  std::vector<std::filesystem::path> paths = detail::list_mcap_files(bag_dir);
  if (paths.empty()) {throw BagError(bag_dir.string() + ": no .mcap files to reindex");}
  BagMetadata old;
  bool have_old = false;
  if (std::filesystem::exists(bag_dir / kMetadataFileName, ec)) {
    try {
      old = read_metadata_file(bag_dir);
      have_old = true;
    } catch (const std::exception &) {
      have_old = false;   // a damaged metadata.yaml is what reindex replaces
    }
  }
  McapReaderOptions ro;
  ro.recover = true;
  std::vector<McapReader> readers;
  std::vector<std::filesystem::path> kept;
  for (const auto & p : paths) {
    ReindexResult::File f;
    f.path = p;
    report("scanning " + p.string());
    McapReader r;
    try {
      r.open(p, ro);
    } catch (const BagError & e) {
      f.stop_reason = std::string(e.what()) + "; file left out of the bag";
      f.bytes_dropped = std::filesystem::file_size(p, ec);
      result.files.push_back(std::move(f));
      continue;
    }
    const McapSummary & s = r.summary();
    f.messages_kept = s.statistics.message_count;
    f.chunks_kept = s.statistics.chunk_count;
    f.bytes_dropped = s.file_size - s.valid_end;
    f.stop_reason = s.stop_reason;
    result.files.push_back(std::move(f));
    readers.push_back(std::move(r));
    kept.push_back(p);
  }
  std::vector<const McapReader *> ptrs;
  std::vector<std::string> rel;
  for (std::size_t i = 0; i < readers.size(); ++i) {
    ptrs.push_back(&readers[i]);
    rel.push_back(kept[i].filename().string());
  }
  BagMetadata md = detail::derive_metadata(ptrs, rel, nullptr);
  if (have_old) {
    md.ros_distro = old.ros_distro;
    md.custom_data = old.custom_data;
    // QoS and hashes from the old metadata fill gaps left by channels without them.
    for (auto & t : md.topics_with_message_count) {
      for (const auto & o : old.topics_with_message_count) {
        if (o.topic_metadata.name != t.topic_metadata.name) {continue;}
        if (t.topic_metadata.offered_qos_profiles.empty()) {
          t.topic_metadata.offered_qos_profiles = o.topic_metadata.offered_qos_profiles;
        }
        if (t.topic_metadata.type_description_hash.empty()) {
          t.topic_metadata.type_description_hash = o.topic_metadata.type_description_hash;
        }
      }
    }
  }
  const std::string md_yaml = metadata_to_yaml(md);

  for (std::size_t i = 0; i < readers.size(); ++i) {
    const McapReader & r = readers[i];
    const McapSummary & s = r.summary();
    McapWriterOptions wo;
    wo.profile = s.header.profile;
    wo.library = s.header.library.empty() ? "mantis_bag reindex" : s.header.library;
    // Same compression and about the same chunking as the original writer used.
    std::uint64_t largest_chunk = 0;
    bool first_chunk = true;
    for (const auto & c : s.chunks) {
      if (c.kind != ChunkRef::Kind::kChunk) {continue;}
      if (first_chunk) {wo.compression = parse_compression(c.compression);}
      first_chunk = false;
      largest_chunk = std::max(largest_chunk, c.uncompressed_size);
    }
    if (largest_chunk > 0) {wo.chunk_size = largest_chunk;}
    const auto tmp = kept[i].string() + ".reindex.tmp";
    report("rewriting " + kept[i].string() + " (" + std::to_string(s.statistics.message_count) +
      " messages)");
    {
      // Same schema and channel ids, so complete chunks are copied byte for byte (no
      // recompression); messages that were outside chunks are written again one by one.
      McapWriter w;
      w.open(tmp, wo);
      for (const auto & sc : s.schemas) {w.add_schema(sc.id, sc.name, sc.encoding, sc.data);}
      for (const auto & c : s.channels) {
        const std::uint16_t schema = r.schema(c.schema_id) ? c.schema_id : 0;
        w.add_channel(c.id, schema, c.topic, c.message_encoding, c.metadata);
      }
      std::vector<std::byte> record;
      ChunkRecordInfo info;
      for (const auto & ref : s.chunks) {
        if (ref.kind == ChunkRef::Kind::kChunk) {
          r.read_chunk(ref, &record, &info);
          Status st = w.write_chunk_record(record, info);
          if (!st) {throw BagError("reindex: " + st.message());}
          continue;
        }
        r.read_bytes(ref.offset, ref.length, &record);
        // Message record: opcode(1) length(8) channel(2) sequence(4) log(8) publish(8) data.
        MessageRecord m;
        std::memcpy(&m.channel_id, record.data() + 9, 2);
        std::memcpy(&m.sequence, record.data() + 11, 4);
        std::memcpy(&m.log_time, record.data() + 15, 8);
        std::memcpy(&m.publish_time, record.data() + 23, 8);
        m.data = std::span<const std::byte>(record.data() + 31, record.size() - 31);
        Status st = w.write(m);
        if (!st) {throw BagError("reindex: " + st.message());}
      }
      w.add_metadata(kRosbag2MetadataName, {{kRosbag2MetadataKey, md_yaml}});
      w.close();
    }
    std::filesystem::rename(tmp, kept[i], ec);
    if (ec) {throw BagError(kept[i].string() + ": cannot replace with the reindexed file: " +
              ec.message());}
  }
  write_metadata_file(bag_dir, md);
  result.metadata = md;
  return result;
}

}  // namespace mantis_bag
