#include "mantis_detection/dataset_io.hpp"

#include <cmath>
#include <cstdio>
#include <set>
#include <sstream>
#include <stdexcept>

#include <yaml-cpp/yaml.h>

#include "json_support.hpp"

namespace mantis::detection
{

namespace
{

using json::bad;
using json::get;
using json::quoted;

YAML::Node load_file(const std::string & path)
{
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::BadFile &) {
    throw std::invalid_argument("cannot open '" + path + "'");
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument("'" + path + "' is not valid JSON: " + e.what());
  }
}

Box get_box(const YAML::Node & n, const std::string & path, const std::string & where)
{
  const YAML::Node b = n["bbox"];
  if (!b || !b.IsSequence() || b.size() != 4) {
    bad(path, where, "field 'bbox' must be a list [x, y, w, h] of 4 numbers");
  }
  Box box;
  try {
    box = Box{b[0].as<double>(), b[1].as<double>(), b[2].as<double>(), b[3].as<double>()};
  } catch (const YAML::Exception &) {
    bad(path, where, "field 'bbox' must be a list [x, y, w, h] of 4 numbers");
  }
  if (!(box.w >= 0.0) || !(box.h >= 0.0)) {
    bad(path, where, "bbox width and height must be >= 0");
  }
  return box;
}

std::string num(double v) {return json::number(v, 6);}

}  // namespace

GroundTruthFile load_ground_truth(const std::string & path, double max_occlusion)
{
  const YAML::Node root = load_file(path);
  if (!root.IsMap()) {
    bad(path, "top level", "expected an object with 'images' and 'annotations'");
  }
  GroundTruthFile out;
  std::set<int> ids;
  if (root["images"]) {
    if (!root["images"].IsSequence()) {
      bad(path, "top level", "'images' must be a list");
    }
    std::size_t i = 0;
    for (const auto & im : root["images"]) {
      const int id = get<int>(im, "id", path, "images[" + std::to_string(i) + "]", "an integer");
      out.image_ids.push_back(id);
      ids.insert(id);
      ++i;
    }
  }
  if (!root["annotations"] || !root["annotations"].IsSequence()) {
    bad(path, "top level", "missing list 'annotations'");
  }
  std::size_t i = 0;
  for (const auto & a : root["annotations"]) {
    const std::string where = "annotations[" + std::to_string(i) + "]";
    GroundTruth g;
    g.image_id = get<int>(a, "image_id", path, where, "an integer");
    if (!ids.empty() && ids.count(g.image_id) == 0) {
      bad(path, where, "image_id " + std::to_string(g.image_id) + " is not in 'images'");
    }
    g.class_name = get<std::string>(a, "class", path, where, "a string");
    g.box = get_box(a, path, where);
    const double occlusion = a["occlusion"] ? get<double>(a, "occlusion", path, where, "a number in [0, 1]") : 0.0;
    if (!(occlusion >= 0.0 && occlusion <= 1.0)) {
      bad(path, where, "field 'occlusion' must be a number in [0, 1]");
    }
    const bool difficult = a["difficult"] ? get<bool>(a, "difficult", path, where, "true or false") : false;
    g.difficult = difficult || occlusion > max_occlusion;
    out.annotations.push_back(g);
    ++i;
  }
  return out;
}

std::vector<Detection> load_detections(const std::string & path)
{
  const YAML::Node root = load_file(path);
  YAML::Node list = root;
  if (root.IsMap()) {
    list = root["detections"];
  }
  if (!list || !list.IsSequence()) {
    bad(path, "top level", "expected a list of detections or an object with a 'detections' list");
  }
  std::vector<Detection> out;
  std::size_t i = 0;
  for (const auto & d : list) {
    const std::string where = "detections[" + std::to_string(i) + "]";
    Detection x;
    x.image_id = get<int>(d, "image_id", path, where, "an integer");
    x.class_name = get<std::string>(d, "class", path, where, "a string");
    x.box = get_box(d, path, where);
    x.score = get<double>(d, "score", path, where, "a number");
    if (!std::isfinite(x.score)) {
      bad(path, where, "field 'score' must be finite");
    }
    out.push_back(x);
    ++i;
  }
  return out;
}

std::string detections_to_json(const std::vector<Detection> & detections)
{
  std::ostringstream o;
  o << "{\"detections\": [";
  for (std::size_t i = 0; i < detections.size(); ++i) {
    const auto & d = detections[i];
    o << (i ? ",\n  " : "\n  ") << "{\"image_id\": " << d.image_id << ", \"class\": " << quoted(d.class_name)
      << ", \"bbox\": [" << num(d.box.x) << ", " << num(d.box.y) << ", " << num(d.box.w) << ", "
      << num(d.box.h) << "], \"score\": " << num(d.score) << "}";
  }
  o << "\n]}\n";
  return o.str();
}

std::string evaluation_to_json(const std::map<std::string, ClassEvaluation> & results,
  const std::string & detector_name)
{
  std::ostringstream o;
  o << "{\"classes\": {";
  bool first = true;
  for (const auto & [name, r] : results) {
    o << (first ? "" : ", ") << quoted(name) << ": {" << quoted(detector_name) << ": {\"ap\": "
      << num(r.average_precision) << ", \"max_f1\": " << num(r.max_f1) << ", \"num_ground_truth\": "
      << r.num_ground_truth << ", \"num_detections\": " << r.num_detections << ", \"true_positives\": "
      << r.true_positives << "}}";
    first = false;
  }
  o << "}}";
  return o.str();
}

std::string evaluations_to_json(
  const std::vector<std::pair<std::string, std::map<std::string, ClassEvaluation>>> & per_detector)
{
  std::set<std::string> classes;
  for (const auto & [det, res] : per_detector) {
    for (const auto & [cls, r] : res) {
      classes.insert(cls);
    }
  }
  std::ostringstream o;
  o << "{\"classes\": {";
  bool first_class = true;
  for (const auto & cls : classes) {
    o << (first_class ? "" : ", ") << quoted(cls) << ": {";
    first_class = false;
    bool first = true;
    for (const auto & [det, res] : per_detector) {
      const auto it = res.find(cls);
      if (it == res.end()) {
        continue;
      }
      const auto & r = it->second;
      o << (first ? "" : ", ") << quoted(det) << ": {\"ap\": " << num(r.average_precision) << ", \"max_f1\": " <<
        num(r.max_f1) << ", \"num_ground_truth\": " << r.num_ground_truth << ", \"num_detections\": " <<
        r.num_detections << ", \"true_positives\": " << r.true_positives << "}";
      first = false;
    }
    o << "}";
  }
  o << "}}";
  return o.str();
}

}  // namespace mantis::detection
