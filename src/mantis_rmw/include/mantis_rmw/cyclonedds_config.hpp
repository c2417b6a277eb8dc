// The Cyclone DDS domain configuration the Mantis plugin applies. Public so that
// tools comparing against Cyclone's own programs (mantis-bench-runtime runs
// ddsperf with it as CYCLONEDDS_URI) use exactly the same settings. Plain string
// building: no DDS dependency.
//
// What is set and why (see REFERENCES.md "Large messages"; ros2/ros2#946,
// cyclonedds#484): Cyclone over UDP with the kernel's default socket receive
// buffer (here 208 KiB) drops fragments of multi-megabyte samples faster than
// it can re-request them, so 4-8 MB images stall or are lost.
//
// Always:
//   Internal/SocketReceiveBufferSize min="default" max="16MiB"
//     Ask the kernel for a 16 MiB receive buffer (room for two 8 MB images in
//     flight) but accept whatever it grants: Linux caps it at
//     net.core.rmem_max (4 MiB on the development machine), so raise that
//     with `sysctl -w net.core.rmem_max=16777216` for the full effect.
//     "default" as minimum means a small rmem_max never stops a participant
//     from starting.
// With ParticipantOptions::localhost_only:
//   General/Interfaces/NetworkInterface address="127.0.0.1" multicast="true"
//     Use only the loopback interface (also for SPDP multicast discovery), so
//     nothing leaves the host.
//   General/MaxMessageSize 65000B, General/FragmentSize 62000B
//     Loopback's MTU is 64 KiB: 62 KB fragments cut an 8 MB sample into ~130
//     datagrams instead of ~6200 1344-byte ones, which is far less work per
//     sample and far fewer packets for the receive buffer to hold. Not used on
//     real networks, where it would mean IP fragmentation.
//
// The user's CYCLONEDDS_URI (files or XML fragments) is appended after this
// configuration, so every setting above can be overridden there.
#pragma once

#include <string>

namespace mantis::rmw {

/// The configuration string the Cyclone plugin passes to dds_create_domain():
/// our XML, then CYCLONEDDS_URI's content when set (comma-separated, later
/// wins). Also valid as a CYCLONEDDS_URI value for Cyclone's own tools.
std::string cyclonedds_domain_config(bool localhost_only);

}  // namespace mantis::rmw
