#include "mantis_rmw/qos.hpp"

#include <stdexcept>
#include <string>

namespace mantis::rmw {

namespace {

std::string duration_to_string(DurationNs d) {
  if (d == kInfiniteDuration) {
    return "inf";
  }
  return std::to_string(d) + "ns";
}

void require_positive(DurationNs d, const char* field) {
  if (d <= 0) {
    throw std::invalid_argument(std::string("QosProfile.") + field +
                                " must be > 0 ns or kInfiniteDuration, got " + std::to_string(d));
  }
}

void append_reason(std::string& reason, const std::string& part) {
  if (!reason.empty()) {
    reason += "; ";
  }
  reason += part;
}

QosProfile make(Reliability r, Durability d, std::int32_t depth) {
  QosProfile q;
  q.reliability = r;
  q.durability = d;
  q.history = History::keep_last;
  q.depth = depth;
  return q;
}

}  // namespace

void QosProfile::validate() const {
  if (history == History::keep_last && depth < 1) {
    throw std::invalid_argument("QosProfile.depth must be >= 1 with keep_last history, got " +
                                std::to_string(depth));
  }
  require_positive(deadline, "deadline");
  require_positive(lifespan, "lifespan");
  require_positive(liveliness_lease_duration, "liveliness_lease_duration");
}

QosProfile QosProfile::sensor_data() { return make(Reliability::best_effort, Durability::volatile_, 5); }
QosProfile QosProfile::default_profile() { return make(Reliability::reliable, Durability::volatile_, 10); }
QosProfile QosProfile::services() { return make(Reliability::reliable, Durability::volatile_, 10); }
QosProfile QosProfile::parameters() { return make(Reliability::reliable, Durability::volatile_, 1000); }
QosProfile QosProfile::parameter_events() { return make(Reliability::reliable, Durability::volatile_, 1000); }
QosProfile QosProfile::system_default() { return default_profile(); }

const char* to_string(Reliability v) { return v == Reliability::reliable ? "reliable" : "best_effort"; }
const char* to_string(Durability v) { return v == Durability::transient_local ? "transient_local" : "volatile"; }
const char* to_string(History v) { return v == History::keep_all ? "keep_all" : "keep_last"; }
const char* to_string(Liveliness v) {
  switch (v) {
    case Liveliness::automatic: return "automatic";
    case Liveliness::manual_by_participant: return "manual_by_participant";
    case Liveliness::manual_by_topic: return "manual_by_topic";
  }
  return "unknown";
}

std::string to_string(const QosProfile& qos) {
  std::string s;
  s.append(to_string(qos.reliability)).append(", ").append(to_string(qos.durability)).append(", ");
  s.append(to_string(qos.history));
  if (qos.history == History::keep_last) {
    s.append("(").append(std::to_string(qos.depth)).append(")");
  }
  s.append(", deadline=").append(duration_to_string(qos.deadline));
  s.append(", lifespan=").append(duration_to_string(qos.lifespan));
  s.append(", liveliness=").append(to_string(qos.liveliness));
  s.append("(").append(duration_to_string(qos.liveliness_lease_duration)).append(")");
  return s;
}

QosCompatibility check_qos_compatibility(const QosProfile& offered, const QosProfile& requested) {
  QosCompatibility result;
  if (offered.reliability == Reliability::best_effort && requested.reliability == Reliability::reliable) {
    append_reason(result.reason, "reliability: offered best_effort, requested reliable");
  }
  if (offered.durability == Durability::volatile_ && requested.durability == Durability::transient_local) {
    append_reason(result.reason, "durability: offered volatile, requested transient_local");
  }
  if (offered.deadline > requested.deadline) {
    append_reason(result.reason, "deadline: offered period " + duration_to_string(offered.deadline) +
                                     " is longer than requested " + duration_to_string(requested.deadline));
  }
  if (offered.liveliness < requested.liveliness) {
    append_reason(result.reason, std::string("liveliness: offered ") + to_string(offered.liveliness) +
                                     ", requested " + to_string(requested.liveliness));
  }
  if (offered.liveliness_lease_duration > requested.liveliness_lease_duration) {
    append_reason(result.reason, "liveliness lease: offered " +
                                     duration_to_string(offered.liveliness_lease_duration) +
                                     " is longer than requested " +
                                     duration_to_string(requested.liveliness_lease_duration));
  }
  result.compatible = result.reason.empty();
  return result;
}

}  // namespace mantis::rmw
