#include "codec.hpp"

#include <lz4frame.h>
#include <zlib.h>
#include <zstd.h>

#include <algorithm>
#if defined(__x86_64__)
#include <immintrin.h>
#endif
#include <cstring>

#include "mantis_bag/status.hpp"

namespace mantis_bag::detail
{

namespace
{

#if defined(__x86_64__)
// CRC-32 (IEEE, reflected) by carry-less multiplication folding: four 128-bit lanes are folded
// forward 512 bits at a time, then into one lane, 128 bits at a time. The folded 16-byte lane
// is congruent to the data it replaces, so its CRC (finished with zlib, together with the
// unfolded tail) is the CRC of the whole input. Fold constants are x^(512+-32) and
// x^(128+-32) mod P, bit-reflected (the values used by the Linux and zlib-ng kernels).
__attribute__((target("pclmul,sse4.1"))) inline __m128i fold(__m128i x, __m128i k)
{
  return _mm_xor_si128(_mm_clmulepi64_si128(x, k, 0x00), _mm_clmulepi64_si128(x, k, 0x11));
}

__attribute__((target("pclmul,sse4.1"))) inline __m128i load(const std::uint8_t * q)
{
  return _mm_loadu_si128(reinterpret_cast<const __m128i *>(q));
}

// Folds the 512-bit state (four 128-bit lanes) over the rest of the data and finishes the CRC.
__attribute__((target("pclmul,sse4.1")))
std::uint32_t crc32_finish(
  __m128i x0, __m128i x1, __m128i x2, __m128i x3, const std::uint8_t * p, std::size_t n)
{
  const __m128i k512 = _mm_set_epi64x(0x1c6e41596LL, 0x154442bd4LL);
  const __m128i k128 = _mm_set_epi64x(0x0ccaa009eLL, 0x1751997d0LL);
  while (n >= 64) {
    x0 = _mm_xor_si128(fold(x0, k512), load(p));
    x1 = _mm_xor_si128(fold(x1, k512), load(p + 16));
    x2 = _mm_xor_si128(fold(x2, k512), load(p + 32));
    x3 = _mm_xor_si128(fold(x3, k512), load(p + 48));
    p += 64;
    n -= 64;
  }
  x0 = _mm_xor_si128(fold(x0, k128), x1);
  x0 = _mm_xor_si128(fold(x0, k128), x2);
  x0 = _mm_xor_si128(fold(x0, k128), x3);
  while (n >= 16) {
    x0 = _mm_xor_si128(fold(x0, k128), load(p));
    p += 16;
    n -= 16;
  }
  alignas(16) std::uint8_t lane[16];
  _mm_store_si128(reinterpret_cast<__m128i *>(lane), x0);
  // Register 0 after the fold: zlib's crc argument is the inverted register.
  std::uint32_t c = static_cast<std::uint32_t>(::crc32_z(0xFFFFFFFFu, lane, 16));
  return static_cast<std::uint32_t>(::crc32_z(c, p, n));
}

__attribute__((target("pclmul,sse4.1")))
std::uint32_t crc32_pclmul(std::uint32_t crc, const std::uint8_t * p, std::size_t n)
{
  __m128i x0 = _mm_xor_si128(load(p), _mm_cvtsi32_si128(static_cast<int>(~crc)));
  return crc32_finish(x0, load(p + 16), load(p + 32), load(p + 48), p + 64, n - 64);
}

// Same with 512-bit registers: four zmm registers (16 lanes) fold 2048 bits per step, then
// collapse into the 4-lane state of the 128-bit version. Constants x^(2048+-32) mod P.
__attribute__((target("avx512f,vpclmulqdq"))) inline __m512i fold512(__m512i x, __m512i k)
{
  return _mm512_xor_si512(_mm512_clmulepi64_epi128(x, k, 0x00),
           _mm512_clmulepi64_epi128(x, k, 0x11));
}

__attribute__((target("avx512f,vpclmulqdq,pclmul,sse4.1")))
std::uint32_t crc32_vpclmul(std::uint32_t crc, const std::uint8_t * p, std::size_t n)
{
  const __m512i k2048 = _mm512_set_epi64(0x1322d1430LL, 0x11542778aLL, 0x1322d1430LL,
      0x11542778aLL, 0x1322d1430LL, 0x11542778aLL, 0x1322d1430LL, 0x11542778aLL);
  const __m512i k512 = _mm512_set_epi64(0x1c6e41596LL, 0x154442bd4LL, 0x1c6e41596LL,
      0x154442bd4LL, 0x1c6e41596LL, 0x154442bd4LL, 0x1c6e41596LL, 0x154442bd4LL);
  __m512i z0 = _mm512_xor_si512(_mm512_loadu_si512(p),
      _mm512_set_epi64(0, 0, 0, 0, 0, 0, 0, static_cast<long long>(~crc)));
  __m512i z1 = _mm512_loadu_si512(p + 64);
  __m512i z2 = _mm512_loadu_si512(p + 128);
  __m512i z3 = _mm512_loadu_si512(p + 192);
  p += 256;
  n -= 256;
  while (n >= 256) {
    z0 = _mm512_xor_si512(fold512(z0, k2048), _mm512_loadu_si512(p));
    z1 = _mm512_xor_si512(fold512(z1, k2048), _mm512_loadu_si512(p + 64));
    z2 = _mm512_xor_si512(fold512(z2, k2048), _mm512_loadu_si512(p + 128));
    z3 = _mm512_xor_si512(fold512(z3, k2048), _mm512_loadu_si512(p + 192));
    p += 256;
    n -= 256;
  }
  z0 = _mm512_xor_si512(fold512(z0, k512), z1);
  z0 = _mm512_xor_si512(fold512(z0, k512), z2);
  z0 = _mm512_xor_si512(fold512(z0, k512), z3);
  alignas(64) std::uint8_t lanes[64];
  _mm512_store_si512(lanes, z0);
  return crc32_finish(load(lanes), load(lanes + 16), load(lanes + 32), load(lanes + 48), p, n);
}

bool has_vpclmul()
{
  static const bool ok = __builtin_cpu_supports("avx512f") &&
    __builtin_cpu_supports("vpclmulqdq") && __builtin_cpu_supports("pclmul");
  return ok;
}

bool has_pclmul()
{
  static const bool ok = __builtin_cpu_supports("pclmul") && __builtin_cpu_supports("sse4.1");
  return ok;
}
#endif

}  // namespace

std::uint32_t crc32_update(std::uint32_t crc, const void * data, std::size_t size)
{
#if defined(__x86_64__)
  if (size >= 512 && has_vpclmul()) {
    return crc32_vpclmul(crc, static_cast<const std::uint8_t *>(data), size);
  }
  if (size >= 256 && has_pclmul()) {
    return crc32_pclmul(crc, static_cast<const std::uint8_t *>(data), size);
  }
#endif
  return static_cast<std::uint32_t>(
    ::crc32_z(crc, static_cast<const Bytef *>(data), size));
}

std::uint32_t crc32_reference(std::uint32_t crc, const void * data, std::size_t size)
{
  return static_cast<std::uint32_t>(
    ::crc32_z(crc, static_cast<const Bytef *>(data), size));
}

std::uint32_t crc32_combine(std::uint32_t crc_a, std::uint32_t crc_b, std::uint64_t len_b)
{
  return static_cast<std::uint32_t>(
    ::crc32_combine(crc_a, crc_b, static_cast<z_off_t>(len_b)));
}

struct Compressor::Impl
{
  Compression compression;
  int level;
  ZSTD_CCtx * zstd = nullptr;
  std::vector<std::byte> out;
};

Compressor::Compressor(Compression compression, int level)
: impl_(std::make_unique<Impl>())
{
  impl_->compression = compression;
  impl_->level = level;
  if (compression == Compression::kZstd) {
    impl_->zstd = ZSTD_createCCtx();
    if (impl_->zstd == nullptr) {throw BagError("zstd: cannot create compression context");}
    if (impl_->level == 0) {impl_->level = 1;}
  }
}

Compressor::~Compressor()
{
  if (impl_->zstd != nullptr) {ZSTD_freeCCtx(impl_->zstd);}
}

std::span<const std::byte> Compressor::compress(std::span<const std::byte> in)
{
  auto & out = impl_->out;
  if (impl_->compression == Compression::kLz4) {
    LZ4F_preferences_t prefs;
    std::memset(&prefs, 0, sizeof(prefs));
    prefs.compressionLevel = impl_->level;
    prefs.frameInfo.contentSize = in.size();
    std::size_t bound = LZ4F_compressFrameBound(in.size(), &prefs);
    if (out.size() < bound) {out.resize(bound);}
    std::size_t n = LZ4F_compressFrame(out.data(), out.size(), in.data(), in.size(), &prefs);
    if (LZ4F_isError(n)) {
      throw BagError(std::string("lz4 compression failed: ") + LZ4F_getErrorName(n));
    }
    return {out.data(), n};
  }
  if (impl_->compression == Compression::kZstd) {
    std::size_t bound = ZSTD_compressBound(in.size());
    if (out.size() < bound) {out.resize(bound);}
    std::size_t n = ZSTD_compressCCtx(
      impl_->zstd, out.data(), out.size(), in.data(), in.size(), impl_->level);
    if (ZSTD_isError(n)) {
      throw BagError(std::string("zstd compression failed: ") + ZSTD_getErrorName(n));
    }
    return {out.data(), n};
  }
  return in;
}

namespace
{

// Grows `out` geometrically while data is produced, never past `expected`.
bool grow(std::vector<std::byte> * out, std::uint64_t expected)
{
  if (out->size() >= expected) {return false;}
  std::uint64_t next = std::min<std::uint64_t>(expected, std::max<std::uint64_t>(out->size() * 2, 1));
  out->resize(next);
  return true;
}

}  // namespace

void decompress(
  const std::string & compression, std::span<const std::byte> in, std::uint64_t expected_size,
  std::vector<std::byte> * out, const std::string & where)
{
  // First guess: a modest multiple of the input, so a hostile declared size costs nothing.
  std::uint64_t initial = std::min<std::uint64_t>(
    expected_size, std::max<std::uint64_t>(std::uint64_t{in.size()} * 4, 1 << 16));
  out->resize(initial);
  std::size_t produced = 0;
  std::size_t consumed = 0;
  if (compression == "zstd") {
    ZSTD_DCtx * ctx = ZSTD_createDCtx();
    if (ctx == nullptr) {throw BagError(where + ": cannot create zstd context");}
    std::size_t last = 1;
    while (true) {
      ZSTD_inBuffer ib{in.data(), in.size(), consumed};
      ZSTD_outBuffer ob{out->data(), out->size(), produced};
      last = ZSTD_decompressStream(ctx, &ob, &ib);
      consumed = ib.pos;
      produced = ob.pos;
      if (ZSTD_isError(last)) {
        std::string msg = ZSTD_getErrorName(last);
        ZSTD_freeDCtx(ctx);
        throw BagError(where + ": zstd decompression failed: " + msg);
      }
      if (consumed == in.size() && (last == 0 || produced < out->size())) {break;}
      if (produced == out->size() && !grow(out, expected_size)) {
        // Output is at the declared size but the decoder still has data.
        if (last != 0 || consumed < in.size()) {
          ZSTD_freeDCtx(ctx);
          throw BagError(where + ": zstd data decompresses to more than the declared " +
                  std::to_string(expected_size) + " bytes");
        }
        break;
      }
    }
    ZSTD_freeDCtx(ctx);
    if (last != 0) {throw BagError(where + ": zstd frame is truncated");}
  } else if (compression == "lz4") {
    LZ4F_dctx * ctx = nullptr;
    if (LZ4F_isError(LZ4F_createDecompressionContext(&ctx, LZ4F_VERSION))) {
      throw BagError(where + ": cannot create lz4 context");
    }
    std::size_t hint = 1;
    while (true) {
      std::size_t dst_size = out->size() - produced;
      std::size_t src_size = in.size() - consumed;
      hint = LZ4F_decompress(
        ctx, out->data() + produced, &dst_size, in.data() + consumed, &src_size, nullptr);
      if (LZ4F_isError(hint)) {
        std::string msg = LZ4F_getErrorName(hint);
        LZ4F_freeDecompressionContext(ctx);
        throw BagError(where + ": lz4 decompression failed: " + msg);
      }
      produced += dst_size;
      consumed += src_size;
      if (hint == 0) {
        if (consumed == in.size()) {break;}
        continue;   // another frame follows
      }
      if (consumed == in.size() && dst_size == 0 && src_size == 0) {break;}
      if (produced == out->size() && !grow(out, expected_size)) {
        // Full output; let the decoder confirm nothing is left.
        std::size_t zero = 0;
        std::size_t rest = in.size() - consumed;
        std::byte zero_capacity_output{};  // LZ4F needs a destination pointer, even for 0 bytes
        hint = LZ4F_decompress(ctx, &zero_capacity_output, &zero, in.data() + consumed, &rest, nullptr);
        consumed += rest;
        if (LZ4F_isError(hint) || hint != 0 || consumed != in.size()) {
          LZ4F_freeDecompressionContext(ctx);
          throw BagError(where + ": lz4 data does not end at the declared " +
                  std::to_string(expected_size) + " bytes");
        }
        break;
      }
    }
    LZ4F_freeDecompressionContext(ctx);
    if (hint != 0) {throw BagError(where + ": lz4 frame is truncated");}
  } else {
    throw BagError(where + ": unsupported chunk compression '" + compression + "'");
  }
  if (produced != expected_size) {
    throw BagError(where + ": decompressed " + std::to_string(produced) +
            " bytes, the chunk declares " + std::to_string(expected_size));
  }
  out->resize(produced);
}

}  // namespace mantis_bag::detail
