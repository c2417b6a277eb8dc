// Copyright 2026 Mantis developers. Apache-2.0.
// Helper for the Node.js conformance test (test/js/cdr_conformance.test.js).
//
//   mantis_interfaces_conformance write DIR SEED   C++-serialised samples + expected JSON
//   mantis_interfaces_conformance read DIR         decode DIR/*.js.cdr (written by the JS
//                                                  writer) and print them as DIR/*.cpp.json
//
// The JSON is produced from the typed C++ message (TypeSupport::to_dynamic), not from a
// decoder, so the JS side checks our encoder independently.
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <functional>
#include <iostream>
#include <map>
#include <random>
#include <sstream>
#include <string>
#include <vector>

#include "composition_interfaces/srv/load_node.hpp"
#include "diagnostic_msgs/msg/diagnostic_array.hpp"
#include "mantis_interfaces/dynamic.hpp"
#include "mantis_interfaces/serialization.hpp"
#include "nav_msgs/msg/occupancy_grid.hpp"
#include "rcl_interfaces/msg/log.hpp"
#include "rcl_interfaces/srv/get_parameters.hpp"
#include "random_message.hpp"
#include "rmw_dds_common/msg/participant_entities_info.hpp"
#include "sensor_msgs/msg/camera_info.hpp"
#include "sensor_msgs/msg/image.hpp"
#include "sensor_msgs/msg/joint_state.hpp"
#include "sensor_msgs/msg/laser_scan.hpp"
#include "sensor_msgs/msg/point_cloud2.hpp"
#include "tf2_msgs/msg/tf_message.hpp"
#include "vision_msgs/msg/detection2_d_array.hpp"
#include "vision_msgs/msg/detection3_d_array.hpp"

namespace mi = mantis_interfaces;

namespace
{

struct Entry
{
  std::function<bool(std::mt19937_64 &, std::vector<uint8_t> &, std::string &)> make;
  std::function<bool(const std::vector<uint8_t> &, std::string &, std::string &)> read;
  const mi::TypeInfo * info;
};

template<class T>
Entry entry()
{
  Entry e;
  e.info = &mi::type_info<T>();
  e.make = [](std::mt19937_64 & rng, std::vector<uint8_t> & bytes, std::string & json) {
      const T msg = mi::testing::random_message<T>(rng);
      if (!mi::serialize(msg, bytes).ok()) {return false;}
      mi::DynamicValue v = mi::DynamicValue::make_struct();
      mi::TypeSupport<T>::to_dynamic(msg, v);
      json = mi::to_json(v);
      return true;
    };
  e.read = [](const std::vector<uint8_t> & bytes, std::string & json, std::string & error) {
      T msg;
      const mi::Status st = mi::deserialize(bytes.data(), bytes.size(), msg);
      if (!st.ok()) {
        error = st.message();
        return false;
      }
      mi::DynamicValue v = mi::DynamicValue::make_struct();
      mi::TypeSupport<T>::to_dynamic(msg, v);
      json = mi::to_json(v);
      return true;
    };
  return e;
}

std::vector<Entry> entries()
{
  return {
    entry<sensor_msgs::msg::Image>(), entry<sensor_msgs::msg::PointCloud2>(),
    entry<sensor_msgs::msg::CameraInfo>(), entry<tf2_msgs::msg::TFMessage>(),
    entry<vision_msgs::msg::Detection2DArray>(), entry<vision_msgs::msg::Detection3DArray>(),
    entry<nav_msgs::msg::OccupancyGrid>(), entry<rmw_dds_common::msg::ParticipantEntitiesInfo>(),
    entry<composition_interfaces::srv::LoadNode_Request>(),
    entry<composition_interfaces::srv::LoadNode_Response>(),
    entry<rcl_interfaces::srv::GetParameters_Response>(), entry<rcl_interfaces::msg::Log>(),
    entry<sensor_msgs::msg::LaserScan>(), entry<sensor_msgs::msg::JointState>(),
    entry<diagnostic_msgs::msg::DiagnosticArray>(),
  };
}

std::string file_base(const mi::TypeInfo & info)
{
  std::string s(info.ros_name);
  for (char & c : s) {
    if (c == '/') {c = '.';}
  }
  return s;
}

void write_file(const std::string & path, const void * data, std::size_t n)
{
  std::ofstream f(path, std::ios::binary);
  f.write(static_cast<const char *>(data), static_cast<std::streamsize>(n));
  if (!f) {
    std::cerr << "cannot write " << path << "\n";
    std::exit(2);
  }
}

bool read_file(const std::string & path, std::vector<uint8_t> & out)
{
  std::ifstream f(path, std::ios::binary);
  if (!f) {return false;}
  out.assign(std::istreambuf_iterator<char>(f), {});
  return true;
}

}  // namespace

int main(int argc, char ** argv)
{
  if (argc < 3) {
    std::cerr << "usage: " << argv[0] << " write DIR SEED | read DIR\n";
    return 2;
  }
  const std::string mode = argv[1];
  const std::string dir = argv[2];
  if (mode == "write") {
    const uint64_t seed = argc > 3 ? std::strtoull(argv[3], nullptr, 10) : 1;
    std::mt19937_64 rng(seed);
    std::string index = "[";
    bool first = true;
    for (const Entry & e : entries()) {
      for (int sample = 0; sample < 3; ++sample) {
        std::vector<uint8_t> bytes;
        std::string json;
        if (!e.make(rng, bytes, json)) {
          std::cerr << "cannot serialise " << e.info->ros_name << "\n";
          return 1;
        }
        const std::string base = file_base(*e.info) + "." + std::to_string(sample);
        write_file(dir + "/" + base + ".cdr", bytes.data(), bytes.size());
        write_file(dir + "/" + base + ".json", json.data(), json.size());
        if (sample == 0) {
          const std::string schema(e.info->schema);
          write_file(dir + "/" + file_base(*e.info) + ".schema", schema.data(), schema.size());
        }
        index += std::string(first ? "" : ",") + "{\"type\":\"" + std::string(e.info->ros_name) +
          "\",\"base\":\"" + base + "\",\"schema\":\"" + file_base(*e.info) + ".schema\"}";
        first = false;
      }
    }
    index += "]";
    write_file(dir + "/index.json", index.data(), index.size());
    return 0;
  }
  if (mode == "read") {
    std::map<std::string, const Entry *> by_base;
    const std::vector<Entry> all = entries();
    int failures = 0;
    for (const Entry & e : all) {
      for (int sample = 0; sample < 3; ++sample) {
        const std::string base = file_base(*e.info) + "." + std::to_string(sample);
        std::vector<uint8_t> bytes;
        if (!read_file(dir + "/" + base + ".js.cdr", bytes)) {continue;}
        std::string json, error;
        if (!e.read(bytes, json, error)) {
          std::cerr << base << ": " << error << "\n";
          ++failures;
          continue;
        }
        write_file(dir + "/" + base + ".cpp.json", json.data(), json.size());
      }
    }
    return failures == 0 ? 0 : 1;
  }
  std::cerr << "unknown mode " << mode << "\n";
  return 2;
}
