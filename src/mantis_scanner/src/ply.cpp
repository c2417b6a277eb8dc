#include <mantis_scanner/ply.hpp>

#include <cmath>
#include <cstring>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace mantis_scanner
{

void write_ply(const std::string & path, const std::vector<PlyPoint> & pts, PlyFormat format)
{
  std::ofstream os(path, std::ios::binary);
  if (!os) {
    throw std::runtime_error("cannot write PLY file '" + path + "'");
  }
  os << "ply\nformat " << (format == PlyFormat::kAscii ? "ascii" : "binary_little_endian") << " 1.0\n";
  os << "comment mantis_scanner camera optical frame (x right, y down, z forward), metres\n";
  os << "element vertex " << pts.size() << "\n";
  os << "property float x\nproperty float y\nproperty float z\nproperty float intensity\nend_header\n";
  if (format == PlyFormat::kAscii) {
    os.precision(7);
    for (const auto & p : pts) {
      os << p.x << ' ' << p.y << ' ' << p.z << ' ' << p.intensity << '\n';
    }
  } else {
    static_assert(sizeof(PlyPoint) == 16, "PlyPoint must be 4 packed floats");
    const std::uint16_t probe = 1;
    std::uint8_t first = 0;
    std::memcpy(&first, &probe, 1);
    if (first != 1) {
      throw std::runtime_error("write_ply: binary output needs a little-endian host");
    }
    os.write(reinterpret_cast<const char *>(pts.data()), static_cast<std::streamsize>(pts.size() * sizeof(PlyPoint)));
  }
  if (!os) {
    throw std::runtime_error("error while writing PLY file '" + path + "'");
  }
}

void write_ply(const std::string & path, const cv::Mat & cloud, PlyFormat format)
{
  if (cloud.type() != CV_32FC4) {
    throw std::invalid_argument("write_ply: organised cloud must be CV_32FC4");
  }
  std::vector<PlyPoint> pts;
  for (int v = 0; v < cloud.rows; ++v) {
    const cv::Vec4f * r = cloud.ptr<cv::Vec4f>(v);
    for (int u = 0; u < cloud.cols; ++u) {
      if (!std::isnan(r[u][2])) {
        pts.push_back({r[u][0], r[u][1], r[u][2], r[u][3]});
      }
    }
  }
  write_ply(path, pts, format);
}

void write_ply(const std::string & path, const std::vector<ScanPoint> & points, PlyFormat format)
{
  std::vector<PlyPoint> pts;
  pts.reserve(points.size());
  for (const auto & p : points) {
    pts.push_back({p.x, p.y, p.z, p.intensity});
  }
  write_ply(path, pts, format);
}

std::vector<PlyPoint> read_ply(const std::string & path)
{
  std::ifstream is(path, std::ios::binary);
  if (!is) {
    throw std::runtime_error("cannot open PLY file '" + path + "'");
  }
  std::string line;
  std::getline(is, line);
  if (line != "ply") {
    throw std::runtime_error("PLY file '" + path + "': missing 'ply' magic");
  }
  bool ascii = false, binary = false;
  size_t count = 0;
  std::vector<std::string> props;
  bool in_vertex = false;
  while (std::getline(is, line)) {
    std::istringstream ls(line);
    std::string w;
    ls >> w;
    if (w == "format") {
      std::string f;
      ls >> f;
      ascii = f == "ascii";
      binary = f == "binary_little_endian";
      if (!ascii && !binary) {
        throw std::runtime_error("PLY file '" + path + "': unsupported format '" + f + "'");
      }
    } else if (w == "element") {
      std::string name;
      ls >> name >> count;
      in_vertex = name == "vertex";
      if (!in_vertex) {
        throw std::runtime_error("PLY file '" + path + "': unexpected element '" + name + "'");
      }
    } else if (w == "property" && in_vertex) {
      std::string type, name;
      ls >> type >> name;
      if (type != "float" && type != "float32") {
        throw std::runtime_error("PLY file '" + path + "': property '" + name + "' is not float");
      }
      props.push_back(name);
    } else if (w == "end_header") {
      break;
    }
  }
  if (props.size() < 3 || props[0] != "x" || props[1] != "y" || props[2] != "z") {
    throw std::runtime_error("PLY file '" + path + "': expected vertex properties x y z first");
  }
  const bool has_i = props.size() > 3 && props[3] == "intensity";
  std::vector<PlyPoint> pts(count);
  std::vector<float> vals(props.size());
  for (size_t i = 0; i < count; ++i) {
    if (ascii) {
      for (auto & v : vals) {
        is >> v;
      }
    } else {
      is.read(reinterpret_cast<char *>(vals.data()), static_cast<std::streamsize>(vals.size() * sizeof(float)));
    }
    if (!is) {
      throw std::runtime_error("PLY file '" + path + "': truncated at vertex " + std::to_string(i));
    }
    pts[i] = {vals[0], vals[1], vals[2], has_i ? vals[3] : 0.0f};
  }
  return pts;
}

}  // namespace mantis_scanner
