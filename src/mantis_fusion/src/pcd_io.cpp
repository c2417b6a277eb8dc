#include "mantis_fusion/pcd_io.hpp"

#include <cstring>
#include <filesystem>
#include <limits>
#include <stdexcept>

// The only translation unit that includes PCL (slow to compile; kept out of public headers).
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

namespace mantis_fusion {

namespace {

const pcl::PCLPointField* find_field(const pcl::PCLPointCloud2& c, const std::string& name) {
  for (const auto& f : c.fields) {
    if (f.name == name) return &f;
  }
  return nullptr;
}

}  // namespace

OrganizedCloud load_organized_pcd(const std::string& path) {
  if (!std::filesystem::exists(path)) throw std::runtime_error("load_organized_pcd: no such file " + path);
  pcl::PCLPointCloud2 cloud;
  pcl::PCDReader reader;
  if (reader.read(path, cloud) < 0) throw std::runtime_error("load_organized_pcd: PCL cannot read " + path);
  if (cloud.height <= 1) {
    throw std::runtime_error("load_organized_pcd: " + path + " is not organised (height " +
                             std::to_string(cloud.height) + ")");
  }
  const pcl::PCLPointField* fx = find_field(cloud, "x");
  const pcl::PCLPointField* fy = find_field(cloud, "y");
  const pcl::PCLPointField* fz = find_field(cloud, "z");
  for (const auto* f : {fx, fy, fz}) {
    if (f == nullptr || f->datatype != pcl::PCLPointField::FLOAT32) {
      throw std::runtime_error("load_organized_pcd: " + path + " needs float32 fields x, y, z");
    }
  }
  const pcl::PCLPointField* frgb = find_field(cloud, "rgba");
  if (frgb == nullptr) frgb = find_field(cloud, "rgb");
  const pcl::PCLPointField* flabel = find_field(cloud, "label");
  const int w = static_cast<int>(cloud.width), h = static_cast<int>(cloud.height);
  OrganizedCloud out;
  out.points.create(h, w, CV_32FC3);
  if (frgb) out.bgr.create(h, w, CV_8UC3);
  if (flabel) out.label.create(h, w, CV_32SC1);
  const float nan = std::numeric_limits<float>::quiet_NaN();
  for (int v = 0; v < h; ++v) {
    for (int u = 0; u < w; ++u) {
      const uint8_t* pt = cloud.data.data() + static_cast<size_t>(v) * cloud.row_step + static_cast<size_t>(u) * cloud.point_step;
      float x, y, z;
      std::memcpy(&x, pt + fx->offset, 4);
      std::memcpy(&y, pt + fy->offset, 4);
      std::memcpy(&z, pt + fz->offset, 4);
      const bool ok = std::isfinite(x) && std::isfinite(y) && std::isfinite(z);
      out.points.at<cv::Vec3f>(v, u) = ok ? cv::Vec3f(x, y, z) : cv::Vec3f(nan, nan, nan);
      if (frgb) {
        uint32_t c;
        std::memcpy(&c, pt + frgb->offset, 4);  // packed 0x(AA)RRGGBB, also when declared float
        out.bgr.at<cv::Vec3b>(v, u) = cv::Vec3b(c & 0xff, (c >> 8) & 0xff, (c >> 16) & 0xff);
      }
      if (flabel) {
        int32_t l = 0;
        if (flabel->datatype == pcl::PCLPointField::UINT32 || flabel->datatype == pcl::PCLPointField::INT32) {
          std::memcpy(&l, pt + flabel->offset, 4);
        } else if (flabel->datatype == pcl::PCLPointField::FLOAT32) {
          float f;
          std::memcpy(&f, pt + flabel->offset, 4);
          l = static_cast<int32_t>(f);
        } else {
          throw std::runtime_error("load_organized_pcd: " + path + " field label has unsupported type");
        }
        out.label.at<int32_t>(v, u) = l;
      }
    }
  }
  return out;
}

}  // namespace mantis_fusion
