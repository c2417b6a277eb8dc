// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef RANDOM_MESSAGE_HPP_
#define RANDOM_MESSAGE_HPP_

#include <cstdint>
#include <random>
#include <vector>

#include "mantis_interfaces/dynamic.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "mantis_interfaces/type_info.hpp"

namespace mantis_interfaces::testing
{

struct RandomOptions
{
  std::size_t max_sequence = 4;   ///< sequences get 0..max_sequence elements
  std::size_t max_bytes = 64;     ///< uint8/byte sequences get 0..max_bytes elements
  std::size_t max_string = 12;
};

/// A random tree for `type`, deterministic for a given generator state. Floats are finite;
/// float32 values are exactly representable; strings are printable ASCII within bounds.
DynamicValue random_value(const TypeInfo & type, std::mt19937_64 & rng, const RandomOptions & o = {});

/// Random content for a generated type T (via the dynamic encoder and the typed decoder).
template<GeneratedMessage T>
T random_message(std::mt19937_64 & rng, const RandomOptions & o = {})
{
  const DynamicValue tree = random_value(TypeSupport<T>::info(), rng, o);
  std::vector<uint8_t> bytes;
  T msg;
  if (!encode_dynamic(TypeSupport<T>::info(), tree, bytes).ok() ||
    !deserialize(bytes.data(), bytes.size(), msg).ok())
  {
    std::abort();   // a bug in the codec itself; the tests check both paths separately
  }
  return msg;
}

}  // namespace mantis_interfaces::testing

#endif  // RANDOM_MESSAGE_HPP_
