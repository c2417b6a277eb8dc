#include "mantis_detection/scene_dataset.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>
#include <cstdio>
#include <filesystem>
#include <set>
#include <sstream>
#include <stdexcept>

#include <opencv2/imgcodecs.hpp>
#include <opencv2/imgproc.hpp>
#include <yaml-cpp/yaml.h>

#include "file_io.hpp"
#include "json_support.hpp"

namespace mantis::detection
{

namespace
{

using json::bad;
using json::get;
using json::quoted;

namespace fs = std::filesystem;

template<typename T>
T get_or(const YAML::Node & n, const char * key, T fallback, const std::string & path,
  const std::string & where, const char * expected)
{
  return n[key] ? get<T>(n, key, path, where, expected) : fallback;
}

std::string num(double v) {return json::number(v, 9);}

/// Reads an image file; `what` names the field in errors.
cv::Mat read_image(const std::string & folder, const std::string & rel, const std::string & json,
  const std::string & where, const char * field, int flags)
{
  const std::string path = (fs::path(folder) / rel).string();
  if (!fs::exists(path)) {
    bad(json, where, std::string("field '") + field + "': file '" + path + "' does not exist");
  }
  cv::Mat m = cv::imread(path, flags);
  if (m.empty()) {
    bad(json, where, std::string("field '") + field + "': '" + path + "' is not a readable image");
  }
  return m;
}

cv::Mat depth_from_png(const cv::Mat & mm, const std::string & json, const std::string & where,
  const char * field, double scale)
{
  if (mm.type() != CV_16UC1) {
    bad(json, where, std::string("field '") + field + "': depth PNG must be 16-bit single channel");
  }
  cv::Mat d(mm.size(), CV_32FC1);
  for (int y = 0; y < mm.rows; ++y) {
    const auto * s = mm.ptr<std::uint16_t>(y);
    auto * o = d.ptr<float>(y);
    for (int x = 0; x < mm.cols; ++x) {
      o[x] = s[x] == 0 ? std::numeric_limits<float>::quiet_NaN() : static_cast<float>(s[x] * scale);
    }
  }
  return d;
}

cv::Mat depth_to_png(const cv::Mat & d, double scale)
{
  cv::Mat mm(d.size(), CV_16UC1);
  for (int y = 0; y < d.rows; ++y) {
    const auto * s = d.ptr<float>(y);
    auto * o = mm.ptr<std::uint16_t>(y);
    for (int x = 0; x < d.cols; ++x) {
      const double v = std::isfinite(s[x]) && s[x] > 0.0f ? std::round(s[x] / scale) : 0.0;
      o[x] = static_cast<std::uint16_t>(std::min(v, 65535.0));
    }
  }
  return mm;
}

/// Normals as 16-bit 3-channel PNG: channel c = 1 + round((n_c + 1) * 32767), 0 = none.
cv::Mat normals_to_png(const cv::Mat & n)
{
  cv::Mat o(n.size(), CV_16UC3);
  for (int y = 0; y < n.rows; ++y) {
    for (int x = 0; x < n.cols; ++x) {
      const cv::Vec3f v = n.at<cv::Vec3f>(y, x);
      cv::Vec3w w(0, 0, 0);
      if (std::isfinite(v[0]) && std::isfinite(v[1]) && std::isfinite(v[2])) {
        for (int c = 0; c < 3; ++c) {
          w[c] = static_cast<std::uint16_t>(1 + std::lround((std::clamp(v[c], -1.0f, 1.0f) + 1.0) * 32767.0));
        }
      }
      o.at<cv::Vec3w>(y, x) = w;
    }
  }
  return o;
}

cv::Mat normals_from_png(const cv::Mat & p, const std::string & json, const std::string & where)
{
  if (p.type() != CV_16UC3) {
    bad(json, where, "field 'normals_file': normals PNG must be 16-bit with 3 channels");
  }
  cv::Mat o(p.size(), CV_32FC3);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int y = 0; y < p.rows; ++y) {
    for (int x = 0; x < p.cols; ++x) {
      const cv::Vec3w w = p.at<cv::Vec3w>(y, x);
      cv::Vec3f v(nan, nan, nan);
      if (w[0] != 0 && w[1] != 0 && w[2] != 0) {
        for (int c = 0; c < 3; ++c) {
          v[c] = static_cast<float>((w[c] - 1) / 32767.0 - 1.0);
        }
      }
      o.at<cv::Vec3f>(y, x) = v;
    }
  }
  return o;
}

void check_size(const cv::Mat & m, const cv::Mat & image, const std::string & json,
  const std::string & where, const char * field)
{
  if (m.size() != image.size()) {
    bad(json, where, std::string("field '") + field + "': image size " + std::to_string(m.cols) + "x" +
      std::to_string(m.rows) + " differs from the colour image's " + std::to_string(image.cols) + "x" +
      std::to_string(image.rows));
  }
}

}  // namespace

SceneInput SceneRecord::input() const
{
  SceneInput in;
  in.image = image;
  in.depth = depth;
  in.scanner_depth = scanner_depth;
  in.intrinsics = intrinsics;
  for (const auto & p : planes) {
    if (p.is_floor) {
      in.floor = p.plane;
    }
    if (p.horizontal || p.is_floor) {
      in.planes.push_back(p.plane);
    }
  }
  return in;
}

SceneDataset load_scene_dataset(const std::string & folder, const LoadOptions & options)
{
  const std::string json = (fs::path(folder) / "dataset.json").string();
  YAML::Node root;
  try {
    root = YAML::LoadFile(json);
  } catch (const YAML::BadFile &) {
    throw std::invalid_argument("cannot open '" + json + "' (a scene dataset folder holds dataset.json)");
  } catch (const YAML::Exception & e) {
    throw std::invalid_argument("'" + json + "' is not valid JSON: " + e.what());
  }
  if (!root.IsMap()) {
    bad(json, "top level", "expected an object with 'format', 'images' and 'annotations'");
  }
  const std::string format = get<std::string>(root, "format", json, "top level", kSceneDatasetFormat);
  if (format != kSceneDatasetFormat) {
    bad(json, "top level", "field 'format' is '" + format + "' (expected " + kSceneDatasetFormat + ")");
  }
  SceneDataset ds;
  ds.folder = folder;
  const double depth_scale = get_or<double>(root, "depth_scale", 0.001, json, "top level", "a positive number (metres per PNG unit)");
  if (!(depth_scale > 0.0)) {
    bad(json, "top level", "field 'depth_scale' must be > 0");
  }
  if (root["info"]) {
    const YAML::Node i = root["info"];
    ds.info.description = get_or<std::string>(i, "description", "", json, "info", "a string");
    ds.info.generator = get_or<std::string>(i, "generator", "", json, "info", "a string");
    ds.info.definition = get_or<std::string>(i, "definition", "", json, "info", "a string");
    ds.info.command = get_or<std::string>(i, "command", "", json, "info", "a string");
  }
  if (root["classes"]) {
    ds.classes = get<std::vector<std::string>>(root, "classes", json, "top level", "a list of class names");
  }
  if (!root["images"] || !root["images"].IsSequence()) {
    bad(json, "top level", "missing list 'images'");
  }
  std::map<int, std::size_t> index;
  std::size_t i = 0;
  for (const auto & im : root["images"]) {
    const std::string where = "images[" + std::to_string(i++) + "]";
    SceneRecord s;
    s.id = get<int>(im, "id", json, where, "an integer");
    if (index.count(s.id) != 0) {
      bad(json, where, "id " + std::to_string(s.id) + " appears twice");
    }
    s.file_name = get<std::string>(im, "file_name", json, where, "a file name relative to the dataset folder");
    s.seed = get_or<std::uint64_t>(im, "seed", 0, json, where, "a non-negative integer");
    const YAML::Node k = im["intrinsics"];
    if (!k || !k.IsMap()) {
      bad(json, where, "missing object 'intrinsics' {fx, fy, cx, cy}");
    }
    s.intrinsics.fx = get<double>(k, "fx", json, where + ".intrinsics", "a positive number (pixels)");
    s.intrinsics.fy = get<double>(k, "fy", json, where + ".intrinsics", "a positive number (pixels)");
    s.intrinsics.cx = get<double>(k, "cx", json, where + ".intrinsics", "a number (pixels)");
    s.intrinsics.cy = get<double>(k, "cy", json, where + ".intrinsics", "a number (pixels)");
    if (!(s.intrinsics.fx > 0.0) || !(s.intrinsics.fy > 0.0)) {
      bad(json, where + ".intrinsics", "fx and fy must be > 0");
    }
    const int width = get<int>(im, "width", json, where, "an integer");
    const int height = get<int>(im, "height", json, where, "an integer");
    if (im["planes"]) {
      if (!im["planes"].IsSequence()) {
        bad(json, where, "field 'planes' must be a list");
      }
      std::size_t j = 0;
      for (const auto & p : im["planes"]) {
        const std::string pw = where + ".planes[" + std::to_string(j++) + "]";
        ScenePlane sp;
        const auto n = get<std::vector<double>>(p, "normal", json, pw, "a list of 3 numbers");
        if (n.size() != 3 || !(std::hypot(n[0], n[1], n[2]) > 0.5)) {
          bad(json, pw, "field 'normal' must be a unit 3-vector");
        }
        sp.plane.normal = Eigen::Vector3d(n[0], n[1], n[2]).normalized();
        sp.plane.offset = get<double>(p, "d", json, pw, "a number (metres)");
        sp.is_floor = get_or<bool>(p, "is_floor", false, json, pw, "true or false");
        sp.horizontal = get_or<bool>(p, "horizontal", false, json, pw, "true or false");
        sp.inliers = get_or<int>(p, "inliers", 0, json, pw, "an integer");
        s.planes.push_back(sp);
      }
    }
    if (options.images) {
      cv::Mat bgr = read_image(folder, s.file_name, json, where, "file_name", cv::IMREAD_UNCHANGED);
      if (bgr.type() == CV_8UC3) {
        cv::cvtColor(bgr, s.image, cv::COLOR_BGR2RGB);
      } else if (bgr.type() == CV_8UC1) {
        s.image = bgr;
      } else {
        bad(json, where, "field 'file_name': colour image must be 8-bit RGB or gray");
      }
      if (s.image.cols != width || s.image.rows != height) {
        bad(json, where, "fields 'width'/'height' differ from the image file's size");
      }
      if (im["depth_file"]) {
        const auto rel = get<std::string>(im, "depth_file", json, where, "a file name");
        s.depth = depth_from_png(read_image(folder, rel, json, where, "depth_file", cv::IMREAD_UNCHANGED),
          json, where, "depth_file", depth_scale);
        check_size(s.depth, s.image, json, where, "depth_file");
      }
      if (options.scanner_depth && im["scanner_depth_file"]) {
        const auto rel = get<std::string>(im, "scanner_depth_file", json, where, "a file name");
        s.scanner_depth = depth_from_png(read_image(folder, rel, json, where, "scanner_depth_file",
          cv::IMREAD_UNCHANGED), json, where, "scanner_depth_file", depth_scale);
        check_size(s.scanner_depth, s.image, json, where, "scanner_depth_file");
      }
      if (options.reflectance && im["reflectance_file"]) {
        const auto rel = get<std::string>(im, "reflectance_file", json, where, "a file name");
        s.reflectance = depth_from_png(read_image(folder, rel, json, where, "reflectance_file",
          cv::IMREAD_UNCHANGED), json, where, "reflectance_file", 1.0 / 64.0);
        check_size(s.reflectance, s.image, json, where, "reflectance_file");
      }
      if (options.normals && im["normals_file"]) {
        const auto rel = get<std::string>(im, "normals_file", json, where, "a file name");
        s.normals = normals_from_png(read_image(folder, rel, json, where, "normals_file", cv::IMREAD_UNCHANGED),
          json, where);
        check_size(s.normals, s.image, json, where, "normals_file");
      }
      if (options.plane_labels && im["plane_labels_file"]) {
        const auto rel = get<std::string>(im, "plane_labels_file", json, where, "a file name");
        s.plane_labels = read_image(folder, rel, json, where, "plane_labels_file", cv::IMREAD_UNCHANGED);
        if (s.plane_labels.type() != CV_16UC1) {
          bad(json, where, "field 'plane_labels_file': must be a 16-bit single-channel PNG");
        }
        check_size(s.plane_labels, s.image, json, where, "plane_labels_file");
      }
    }
    index[s.id] = ds.scenes.size();
    ds.scenes.push_back(std::move(s));
  }
  if (!root["annotations"] || !root["annotations"].IsSequence()) {
    bad(json, "top level", "missing list 'annotations'");
  }
  i = 0;
  std::set<std::string> seen;
  for (const auto & a : root["annotations"]) {
    const std::string where = "annotations[" + std::to_string(i++) + "]";
    const int image_id = get<int>(a, "image_id", json, where, "an integer");
    const auto it = index.find(image_id);
    if (it == index.end()) {
      bad(json, where, "image_id " + std::to_string(image_id) + " is not in 'images'");
    }
    SceneLabel l;
    l.class_name = get<std::string>(a, "class", json, where, "a string");
    const auto b = get<std::vector<double>>(a, "bbox", json, where, "a list [x, y, w, h] of 4 numbers");
    if (b.size() != 4 || !(b[2] >= 0.0) || !(b[3] >= 0.0)) {
      bad(json, where, "field 'bbox' must be a list [x, y, w, h] with w, h >= 0");
    }
    l.box = Box{b[0], b[1], b[2], b[3]};
    l.occlusion = get_or<double>(a, "occlusion", 0.0, json, where, "a number in [0, 1]");
    if (!(l.occlusion >= 0.0 && l.occlusion <= 1.0)) {
      bad(json, where, "field 'occlusion' must be in [0, 1]");
    }
    l.truncated = get_or<bool>(a, "truncated", false, json, where, "true or false");
    l.difficult = get_or<bool>(a, "difficult", false, json, where, "true or false");
    seen.insert(l.class_name);
    ds.scenes[it->second].labels.push_back(l);
  }
  if (ds.classes.empty()) {
    ds.classes.assign(seen.begin(), seen.end());
  }
  return ds;
}

void save_scene_images(const std::string & folder, SceneRecord & s)
{
  char stem[64];
  std::snprintf(stem, sizeof(stem), "scene_%05d", s.id);
  const fs::path dir = fs::path(folder) / stem;
  fs::create_directories(dir);
  if (s.file_name.empty()) {
    s.file_name = std::string(stem) + "/color.png";
  }
  auto write = [&](const std::string & rel, const cv::Mat & m) {
    const std::string path = (fs::path(folder) / rel).string();
    if (!cv::imwrite(path, m)) {
      throw std::runtime_error("cannot write '" + path + "'");
    }
  };
  if (s.image.type() == CV_8UC3) {
    cv::Mat bgr;
    cv::cvtColor(s.image, bgr, cv::COLOR_RGB2BGR);
    write(s.file_name, bgr);
  } else {
    write(s.file_name, s.image);
  }
  const std::string base = std::string(stem) + "/";
  if (!s.depth.empty()) {
    write(base + "depth.png", depth_to_png(s.depth, 0.001));
  }
  if (!s.scanner_depth.empty()) {
    write(base + "scanner_depth.png", depth_to_png(s.scanner_depth, 0.001));
  }
  if (!s.reflectance.empty()) {
    write(base + "reflectance.png", depth_to_png(s.reflectance, 1.0 / 64.0));
  }
  if (!s.normals.empty()) {
    write(base + "normals.png", normals_to_png(s.normals));
  }
  if (!s.plane_labels.empty()) {
    write(base + "planes.png", s.plane_labels);
  }
}

void save_scene_dataset_json(const std::string & folder, const SceneDatasetInfo & info,
  const std::vector<std::string> & classes, const std::vector<SceneRecord> & scenes)
{
  std::ostringstream o;
  o << "{\n\"format\": " << quoted(kSceneDatasetFormat) << ",\n";
  o << "\"info\": {\"description\": " << quoted(info.description) << ", \"generator\": " <<
    quoted(info.generator) << ", \"definition\": " << quoted(info.definition) << ", \"command\": " <<
    quoted(info.command) << "},\n";
  o << "\"depth_scale\": 0.001,\n\"classes\": [";
  for (std::size_t i = 0; i < classes.size(); ++i) {
    o << (i ? ", " : "") << quoted(classes[i]);
  }
  o << "],\n\"images\": [";
  for (std::size_t i = 0; i < scenes.size(); ++i) {
    const auto & s = scenes[i];
    char stem[64];
    std::snprintf(stem, sizeof(stem), "scene_%05d/", s.id);
    const std::string base = stem;
    o << (i ? ",\n  " : "\n  ") << "{\"id\": " << s.id << ", \"file_name\": " << quoted(s.file_name) <<
      ", \"width\": " << s.image.cols << ", \"height\": " << s.image.rows << ", \"seed\": " << s.seed;
    if (!s.depth.empty()) {
      o << ", \"depth_file\": " << quoted(base + "depth.png");
    }
    if (!s.scanner_depth.empty()) {
      o << ", \"scanner_depth_file\": " << quoted(base + "scanner_depth.png");
    }
    if (!s.reflectance.empty()) {
      o << ", \"reflectance_file\": " << quoted(base + "reflectance.png");
    }
    if (!s.normals.empty()) {
      o << ", \"normals_file\": " << quoted(base + "normals.png");
    }
    if (!s.plane_labels.empty()) {
      o << ", \"plane_labels_file\": " << quoted(base + "planes.png");
    }
    o << ",\n   \"intrinsics\": {\"fx\": " << num(s.intrinsics.fx) << ", \"fy\": " << num(s.intrinsics.fy) <<
      ", \"cx\": " << num(s.intrinsics.cx) << ", \"cy\": " << num(s.intrinsics.cy) << "},\n   \"planes\": [";
    for (std::size_t j = 0; j < s.planes.size(); ++j) {
      const auto & p = s.planes[j];
      o << (j ? ", " : "") << "{\"normal\": [" << num(p.plane.normal.x()) << ", " << num(p.plane.normal.y()) <<
        ", " << num(p.plane.normal.z()) << "], \"d\": " << num(p.plane.offset) << ", \"is_floor\": " <<
        (p.is_floor ? "true" : "false") << ", \"horizontal\": " << (p.horizontal ? "true" : "false") <<
        ", \"inliers\": " << p.inliers << "}";
    }
    o << "]}";
  }
  o << "\n],\n\"annotations\": [";
  bool first = true;
  for (const auto & s : scenes) {
    for (const auto & l : s.labels) {
      o << (first ? "\n  " : ",\n  ") << "{\"image_id\": " << s.id << ", \"class\": " << quoted(l.class_name) <<
        ", \"bbox\": [" << num(l.box.x) << ", " << num(l.box.y) << ", " << num(l.box.w) << ", " << num(l.box.h) <<
        "], \"occlusion\": " << num(l.occlusion) << ", \"truncated\": " << (l.truncated ? "true" : "false") <<
        ", \"difficult\": " << (l.difficult ? "true" : "false") << "}";
      first = false;
    }
  }
  o << "\n]\n}\n";
  const std::string path = (fs::path(folder) / "dataset.json").string();
  fs::create_directories(folder);
  write_text(path, o.str());
}

std::vector<GroundTruth> ground_truth_of(const std::vector<SceneRecord> & scenes)
{
  std::vector<GroundTruth> gt;
  for (const auto & s : scenes) {
    for (const auto & l : s.labels) {
      gt.push_back(GroundTruth{s.id, l.class_name, l.box, l.difficult});
    }
  }
  return gt;
}

std::vector<Detection> detect_scenes(const ModelSet & models, const std::vector<SceneRecord> & scenes,
  const std::string & detector)
{
  std::vector<Detection> out;
  for (const auto & s : scenes) {
    for (const auto & d : models.detect(s.input(), detector)) {
      out.push_back(Detection{s.id, d.class_name, d.box, d.score});
    }
  }
  return out;
}

}  // namespace mantis::detection
