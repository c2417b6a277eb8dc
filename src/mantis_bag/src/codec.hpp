#pragma once
// CRC32 and chunk compression (internal).

#include <cstddef>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <vector>

#include "mantis_bag/mcap_types.hpp"

namespace mantis_bag::detail
{

/// CRC-32 (IEEE, as zlib/MCAP), continuing from `crc` (0 to start). Uses PCLMUL when present.
std::uint32_t crc32_update(std::uint32_t crc, const void * data, std::size_t size);
/// zlib's byte-wise implementation, for tests of the fast path.
std::uint32_t crc32_reference(std::uint32_t crc, const void * data, std::size_t size);
/// CRC of A||B from crc(A), crc(B) and len(B).
std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b, std::uint64_t len_b);

/// Reusable compressor (keeps its context and output buffer between chunks).
class Compressor
{
public:
  Compressor(Compression compression, int level);
  ~Compressor();
  Compressor(const Compressor &) = delete;
  Compressor & operator=(const Compressor &) = delete;
  /// Compresses `in`; the result stays valid until the next call. Throws BagError.
  std::span<const std::byte> compress(std::span<const std::byte> in);

private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

/// Decompresses `in` ("lz4" frame or "zstd") into `out`, which must come out exactly
/// `expected_size` bytes. Output memory grows with the data actually produced, never beyond
/// expected_size. Throws BagError with `where` in the message.
void decompress(
  const std::string & compression, std::span<const std::byte> in, std::uint64_t expected_size,
  std::vector<std::byte> * out, const std::string & where);

}  // namespace mantis_bag::detail
