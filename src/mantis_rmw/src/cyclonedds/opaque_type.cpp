#include "opaque_type.hpp"

#include <dds/ddsi/q_radmin.h>

#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>

namespace mantis::rmw::cyclone {

namespace {

// Plain CDR, little-endian, no options.
constexpr std::uint8_t kEmptyPayloadHeader[4] = {0x00, 0x01, 0x00, 0x00};

constexpr std::size_t align4(std::size_t n) { return (n + 3u) & ~std::size_t{3}; }

const OpaqueSerdata* as_opaque(const ddsi_serdata* d) { return static_cast<const OpaqueSerdata*>(d); }

// Allocates a serdata with room for `size` payload bytes (zeroed padding
// after them). Returns nullptr on allocation failure or an absurd size.
OpaqueSerdata* make_serdata(const ddsi_sertype* type, ddsi_serdata_kind kind, std::size_t size) {
  if (size > UINT32_MAX - 4u) {
    return nullptr;
  }
  auto* d = new (std::nothrow) OpaqueSerdata();
  if (d == nullptr) {
    return nullptr;
  }
  const std::size_t padded = align4(size);
  d->bytes = allocate_sample_buffer(padded == 0 ? 4 : padded);
  if (!d->bytes) {
    delete d;
    return nullptr;
  }
  if (padded > size) {
    std::memset(d->bytes.get() + size, 0, padded - size);
  }
  ddsi_serdata_init(d, type, kind);
  // Keyless: every sample belongs to the one instance, so one hash for all.
  d->hash = type->serdata_basehash;
  d->size = static_cast<std::uint32_t>(size);
  d->created_ns = dds_time();
  return d;
}

// A key-only serdata: for a keyless type just the encapsulation header.
OpaqueSerdata* make_key_serdata(const ddsi_sertype* type) {
  OpaqueSerdata* d = make_serdata(type, SDK_KEY, sizeof kEmptyPayloadHeader);
  if (d != nullptr) {
    std::memcpy(d->bytes.get(), kEmptyPayloadHeader, sizeof kEmptyPayloadHeader);
  }
  return d;
}

// ---- serdata operations ----

bool sd_eqkey(const ddsi_serdata*, const ddsi_serdata*) { return true; }

uint32_t sd_get_size(const ddsi_serdata* d) { return as_opaque(d)->size; }

ddsi_serdata* sd_from_ser(const ddsi_sertype* type, ddsi_serdata_kind kind, const nn_rdata* fragchain,
                          size_t size) {
  if (kind != SDK_DATA) {
    return make_key_serdata(type);
  }
  OpaqueSerdata* d = make_serdata(type, kind, size);
  if (d == nullptr) {
    return nullptr;
  }
  // Fragments are byte ranges [min, maxp1) of the sample, in order, possibly
  // overlapping; copy only the part of each beyond what we already have.
  std::size_t have = 0;
  for (const nn_rdata* f = fragchain; f != nullptr; f = f->nextfrag) {
    if (f->maxp1 <= have) {
      continue;
    }
    if (f->min > have || f->maxp1 > size) {
      // A hole or an overrun: not a sample we can represent.
      ddsi_serdata_unref(d);
      return nullptr;
    }
    const unsigned char* payload = NN_RMSG_PAYLOADOFF(f->rmsg, NN_RDATA_PAYLOAD_OFF(f));
    std::memcpy(d->bytes.get() + have, payload + (have - f->min), f->maxp1 - have);
    have = f->maxp1;
  }
  if (have != size) {
    ddsi_serdata_unref(d);
    return nullptr;
  }
  return d;
}

ddsi_serdata* sd_from_ser_iov(const ddsi_sertype* type, ddsi_serdata_kind kind, ddsrt_msg_iovlen_t niov,
                              const ddsrt_iovec_t* iov, size_t size) {
  if (kind != SDK_DATA) {
    return make_key_serdata(type);
  }
  OpaqueSerdata* d = make_serdata(type, kind, size);
  if (d == nullptr) {
    return nullptr;
  }
  std::size_t have = 0;
  for (ddsrt_msg_iovlen_t i = 0; i < niov && have < size; ++i) {
    const std::size_t n = std::min<std::size_t>(iov[i].iov_len, size - have);
    std::memcpy(d->bytes.get() + have, iov[i].iov_base, n);
    have += n;
  }
  if (have != size) {
    ddsi_serdata_unref(d);
    return nullptr;
  }
  return d;
}

ddsi_serdata* sd_from_keyhash(const ddsi_sertype* type, const ddsi_keyhash*) {
  // Keyless type: the keyhash carries nothing; the instance is the only one.
  return make_key_serdata(type);
}

ddsi_serdata* sd_from_sample(const ddsi_sertype* type, ddsi_serdata_kind kind, const void* sample) {
  if (kind != SDK_DATA) {
    return make_key_serdata(type);
  }
  const auto* s = static_cast<const OpaqueSample*>(sample);
  if (s == nullptr || (s->data == nullptr && s->size != 0)) {
    return nullptr;
  }
  OpaqueSerdata* d = make_serdata(type, kind, s->size);
  if (d != nullptr && s->size != 0) {
    std::memcpy(d->bytes.get(), s->data, s->size);
    pad_to_multiple_of_4(d);
  }
  return d;
}

void sd_to_ser(const ddsi_serdata* d, size_t off, size_t sz, void* buf) {
  std::memcpy(buf, as_opaque(d)->bytes.get() + off, sz);
}

ddsi_serdata* sd_to_ser_ref(const ddsi_serdata* d, size_t off, size_t sz, ddsrt_iovec_t* ref) {
  ref->iov_base = as_opaque(d)->bytes.get() + off;
  ref->iov_len = static_cast<ddsrt_iov_len_t>(sz);
  return ddsi_serdata_ref(d);
}

void sd_to_ser_unref(ddsi_serdata* d, const ddsrt_iovec_t*) { ddsi_serdata_unref(d); }

bool sd_to_sample(const ddsi_serdata* d, void* sample, void**, void*) {
  auto* s = static_cast<OpaqueSample*>(sample);
  const OpaqueSerdata* od = as_opaque(d);
  s->reception_ns = od->created_ns;
  if (s->out == nullptr) {
    return true;
  }
  try {
    if (od->kind == SDK_DATA) {
      s->out->assign(od->bytes.get(), od->bytes.get() + od->size);
    } else {
      s->out->clear();
    }
  } catch (const std::bad_alloc&) {
    return false;
  }
  return true;
}

ddsi_serdata* sd_to_untyped(const ddsi_serdata* d) {
  OpaqueSerdata* u = make_key_serdata(d->type);
  if (u != nullptr) {
    u->type = nullptr;  // untyped: shared across topics in Cyclone's instance map
  }
  return u;
}

bool sd_untyped_to_sample(const ddsi_sertype*, const ddsi_serdata*, void* sample, void**, void*) {
  auto* s = static_cast<OpaqueSample*>(sample);
  if (s != nullptr && s->out != nullptr) {
    s->out->clear();
  }
  return true;
}

void sd_free(ddsi_serdata* d) { delete static_cast<OpaqueSerdata*>(d); }

size_t sd_print(const ddsi_sertype*, const ddsi_serdata* d, char* buf, size_t bufsize) {
  const int n = std::snprintf(buf, bufsize, "<%u bytes of CDR>", as_opaque(d)->size);
  return n < 0 ? 0 : static_cast<size_t>(n);
}

void sd_get_keyhash(const ddsi_serdata*, ddsi_keyhash* buf, bool) { std::memset(buf, 0, sizeof *buf); }

const ddsi_serdata_ops kSerdataOps = [] {
  ddsi_serdata_ops ops{};
  ops.eqkey = sd_eqkey;
  ops.get_size = sd_get_size;
  ops.from_ser = sd_from_ser;
  ops.from_ser_iov = sd_from_ser_iov;
  ops.from_keyhash = sd_from_keyhash;
  ops.from_sample = sd_from_sample;
  ops.to_ser = sd_to_ser;
  ops.to_ser_ref = sd_to_ser_ref;
  ops.to_ser_unref = sd_to_ser_unref;
  ops.to_sample = sd_to_sample;
  ops.to_untyped = sd_to_untyped;
  ops.untyped_to_sample = sd_untyped_to_sample;
  ops.free = sd_free;
  ops.print = sd_print;
  ops.get_keyhash = sd_get_keyhash;
  // The iceoryx (shared memory) hooks stay null: samples are not fixed-size.
  return ops;
}();

// ---- sertype operations ----

void st_free(ddsi_sertype* st) {
  ddsi_sertype_fini(st);
  delete st;
}

void st_zero_samples(const ddsi_sertype*, void* samples, size_t count) {
  auto* s = static_cast<OpaqueSample*>(samples);
  for (size_t i = 0; i < count; ++i) {
    s[i] = OpaqueSample{};
  }
}

void st_realloc_samples(void** ptrs, const ddsi_sertype*, void* old, size_t oldcount, size_t count) {
  auto* arr = static_cast<OpaqueSample*>(std::realloc(old, count * sizeof(OpaqueSample)));
  if (arr == nullptr && count != 0) {
    std::abort();  // Cyclone offers no way to report this failure.
  }
  for (size_t i = oldcount; i < count; ++i) {
    arr[i] = OpaqueSample{};
  }
  for (size_t i = 0; i < count; ++i) {
    ptrs[i] = &arr[i];
  }
}

void st_free_samples(const ddsi_sertype*, void** ptrs, size_t count, dds_free_op_t op) {
  // Samples own no memory of their own (out points to the caller's buffer).
  if ((op & DDS_FREE_ALL_BIT) != 0 && count > 0) {
    std::free(ptrs[0]);
  }
}

bool st_equal(const ddsi_sertype*, const ddsi_sertype*) {
  // Called only when type name and operations are already equal.
  return true;
}

uint32_t st_hash(const ddsi_sertype*) { return 0; }

size_t st_get_serialized_size(const ddsi_sertype*, const void* sample) {
  return static_cast<const OpaqueSample*>(sample)->size;
}

bool st_serialize_into(const ddsi_sertype*, const void* sample, void* dst, size_t dst_size) {
  const auto* s = static_cast<const OpaqueSample*>(sample);
  if (s->size > dst_size) {
    return false;
  }
  std::memcpy(dst, s->data, s->size);
  return true;
}

const ddsi_sertype_ops kSertypeOps = [] {
  ddsi_sertype_ops ops{};
  ops.version = ddsi_sertype_v0;
  ops.free = st_free;
  ops.zero_samples = st_zero_samples;
  ops.realloc_samples = st_realloc_samples;
  ops.free_samples = st_free_samples;
  ops.equal = st_equal;
  ops.hash = st_hash;
  ops.get_serialized_size = st_get_serialized_size;
  ops.serialize_into = st_serialize_into;
  // type_id/type_map/type_info/derive_sertype stay null: no XTypes type
  // information is sent, so matching is by type name only (as with ROS 2).
  return ops;
}();

}  // namespace

OpaqueSerdata* make_data_serdata(const ddsi_sertype* type, std::size_t size) {
  return make_serdata(type, SDK_DATA, size);
}

void pad_to_multiple_of_4(OpaqueSerdata* d) {
  // DDS-XTypes 7.6.3.1.2: a payload is padded to a multiple of 4 and the
  // two low bits of the encapsulation options count the padding bytes,
  // which then belong to the sample's size (Cyclone's own serialiser does
  // exactly this). Only for a recognisable header (first byte 0).
  const std::size_t size = d->size;
  const std::size_t pad = align4(size) - size;
  if (pad != 0 && size >= 4 && d->bytes[0] == 0x00) {
    d->bytes[3] = static_cast<std::uint8_t>((d->bytes[3] & 0xfcu) | pad);
    d->size = static_cast<std::uint32_t>(size + pad);  // the zeroed padding
  }
}

ddsi_sertype* create_opaque_sertype(const std::string& type_name) {
  auto* st = new ddsi_sertype{};
  ddsi_sertype_init_flags(st, type_name.c_str(), &kSertypeOps, &kSerdataOps,
                          DDSI_SERTYPE_FLAG_TOPICKIND_NO_KEY);
  st->allowed_data_representation = DDS_DATA_REPRESENTATION_FLAG_XCDR1;
  return st;
}

}  // namespace mantis::rmw::cyclone
