#include "mantis_bag/qos_yaml.hpp"

#include <array>
#include <stdexcept>

#include "yaml_nodes.hpp"

namespace mantis_bag
{

namespace
{

// rmw names in enum order (the numeric value is the rmw enum value).
constexpr std::array<std::string_view, 4> kHistory = {
  "system_default", "keep_last", "keep_all", "unknown"};
constexpr std::array<std::string_view, 5> kReliability = {
  "system_default", "reliable", "best_effort", "unknown", "best_available"};
constexpr std::array<std::string_view, 5> kDurability = {
  "system_default", "transient_local", "volatile", "unknown", "best_available"};
constexpr std::array<std::string_view, 6> kLiveliness = {
  "system_default", "automatic", "manual_by_node", "manual_by_topic", "unknown",
  "best_available"};

template<typename E, std::size_t N>
E parse_enum(
  const YAML::Node & node, const std::array<std::string_view, N> & names,
  const std::string & where)
{
  if (!node || !node.IsScalar()) {
    throw std::invalid_argument(where + ": missing or not a scalar");
  }
  const std::string v = node.Scalar();
  for (std::size_t i = 0; i < N; ++i) {
    if (v == names[i]) {return static_cast<E>(i);}
  }
  std::size_t used = 0;
  int n = -1;
  try {
    n = std::stoi(v, &used);
  } catch (const std::exception &) {
    n = -1;
  }
  if (used == v.size() && n >= 0 && static_cast<std::size_t>(n) < N) {return static_cast<E>(n);}
  std::string expected;
  for (auto name : names) {
    if (!expected.empty()) {expected += '|';}
    expected.append(name.data(), name.size());
  }
  throw std::invalid_argument(where + ": expected " + expected + ", got '" + v + "'");
}

template<typename T>
T scalar(const YAML::Node & node, const std::string & where)
{
  if (!node || !node.IsScalar()) {throw std::invalid_argument(where + ": missing or not a scalar");}
  try {
    return node.as<T>();
  } catch (const YAML::Exception &) {
    throw std::invalid_argument(where + ": expected a number or bool, got '" + node.Scalar() + "'");
  }
}

QosDuration parse_duration(const YAML::Node & node, const std::string & where)
{
  if (!node || !node.IsMap()) {throw std::invalid_argument(where + ": expected {sec, nsec}");}
  return {scalar<std::int64_t>(node["sec"], where + ".sec"),
    scalar<std::uint64_t>(node["nsec"], where + ".nsec")};
}

void emit_duration(YAML::Emitter & out, const char * key, const QosDuration & d)
{
  out << YAML::Key << key << YAML::Value << YAML::BeginMap;
  out << YAML::Key << "sec" << YAML::Value << d.sec;
  out << YAML::Key << "nsec" << YAML::Value << d.nsec;
  out << YAML::EndMap;
}

}  // namespace

std::string_view to_string(HistoryPolicy p) {return kHistory[static_cast<std::size_t>(p)];}
std::string_view to_string(ReliabilityPolicy p) {return kReliability[static_cast<std::size_t>(p)];}
std::string_view to_string(DurabilityPolicy p) {return kDurability[static_cast<std::size_t>(p)];}
std::string_view to_string(LivelinessPolicy p) {return kLiveliness[static_cast<std::size_t>(p)];}

namespace detail
{

void emit_qos_profiles(YAML::Emitter & out, const std::vector<QosProfile> & profiles)
{
  out << YAML::BeginSeq;
  for (const auto & q : profiles) {
    out << YAML::BeginMap;
    out << YAML::Key << "history" << YAML::Value << std::string(to_string(q.history));
    out << YAML::Key << "depth" << YAML::Value << q.depth;
    out << YAML::Key << "reliability" << YAML::Value << std::string(to_string(q.reliability));
    out << YAML::Key << "durability" << YAML::Value << std::string(to_string(q.durability));
    emit_duration(out, "deadline", q.deadline);
    emit_duration(out, "lifespan", q.lifespan);
    out << YAML::Key << "liveliness" << YAML::Value << std::string(to_string(q.liveliness));
    emit_duration(out, "liveliness_lease_duration", q.liveliness_lease_duration);
    out << YAML::Key << "avoid_ros_namespace_conventions" << YAML::Value
        << q.avoid_ros_namespace_conventions;
    out << YAML::EndMap;
  }
  out << YAML::EndSeq;
}

std::vector<QosProfile> parse_qos_profiles(const YAML::Node & node, const std::string & source)
{
  if (!node || node.IsNull()) {return {};}
  if (node.IsScalar()) {
    if (node.Scalar().empty()) {return {};}
    YAML::Node inner;
    try {
      inner = YAML::Load(node.Scalar());
    } catch (const YAML::Exception & e) {
      throw std::invalid_argument(source + ": not valid YAML: " + e.what());
    }
    return parse_qos_profiles(inner, source);
  }
  if (!node.IsSequence()) {throw std::invalid_argument(source + ": expected a list of QoS maps");}
  std::vector<QosProfile> out;
  for (std::size_t i = 0; i < node.size(); ++i) {
    const YAML::Node q = node[i];
    const std::string w = source + "[" + std::to_string(i) + "]";
    if (!q.IsMap()) {throw std::invalid_argument(w + ": expected a map");}
    QosProfile p;
    p.history = parse_enum<HistoryPolicy>(q["history"], kHistory, w + ".history");
    p.depth = scalar<std::uint64_t>(q["depth"], w + ".depth");
    p.reliability = parse_enum<ReliabilityPolicy>(q["reliability"], kReliability,
        w + ".reliability");
    p.durability = parse_enum<DurabilityPolicy>(q["durability"], kDurability, w + ".durability");
    p.deadline = parse_duration(q["deadline"], w + ".deadline");
    p.lifespan = parse_duration(q["lifespan"], w + ".lifespan");
    p.liveliness = parse_enum<LivelinessPolicy>(q["liveliness"], kLiveliness, w + ".liveliness");
    p.liveliness_lease_duration = parse_duration(q["liveliness_lease_duration"],
        w + ".liveliness_lease_duration");
    p.avoid_ros_namespace_conventions = scalar<bool>(q["avoid_ros_namespace_conventions"],
        w + ".avoid_ros_namespace_conventions");
    out.push_back(p);
  }
  return out;
}

}  // namespace detail

std::string qos_profiles_to_yaml(const std::vector<QosProfile> & profiles)
{
  YAML::Emitter out;
  detail::emit_qos_profiles(out, profiles);
  return out.c_str();
}

std::vector<QosProfile> qos_profiles_from_yaml(
  const std::string & yaml_text, const std::string & source)
{
  if (yaml_text.empty()) {return {};}
  YAML::Node node;
  try {
    node = YAML::Load(yaml_text);
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument(source + ": not valid YAML: " + e.what());
  }
  return detail::parse_qos_profiles(node, source);
}

}  // namespace mantis_bag
