// Copyright 2026 Mantis developers. Apache-2.0.
#ifndef MANTIS_INTERFACES__TYPE_SUPPORT_HPP_
#define MANTIS_INTERFACES__TYPE_SUPPORT_HPP_

/// @file
/// The light-weight declarations every generated message header includes. The codec
/// implementations live in libmantis_interfaces; user code reaches them through
/// serialization.hpp (typed) or dynamic.hpp / registry.hpp (by type name).

#include <cstddef>

namespace mantis_interfaces
{

class CdrWriter;
class CdrReader;
class DynamicValue;
struct TypeInfo;
struct ServiceInfo;

/// Specialised by the generator for every message type T:
///   static const TypeInfo & info();
///   static std::size_t size(const T &, std::size_t offset);   // end offset after T
///   static void write(CdrWriter &, const T &);
///   static bool read(CdrReader &, T &);
///   static void to_dynamic(const T &, DynamicValue &);
template<class T>
struct TypeSupport;

/// Specialised for every service type S (S::Request, S::Response): static const ServiceInfo & info();
template<class S>
struct ServiceSupport;

/// True for generated message types.
template<class T>
concept GeneratedMessage = requires { TypeSupport<T>::info(); };

}  // namespace mantis_interfaces

#endif  // MANTIS_INTERFACES__TYPE_SUPPORT_HPP_
