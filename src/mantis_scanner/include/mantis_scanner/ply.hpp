// PLY point-cloud files: vertex x y z intensity (float32), ASCII or binary little endian.
#pragma once

#include <mantis_scanner/triangulation.hpp>

#include <string>
#include <vector>

namespace mantis_scanner
{

enum class PlyFormat
{
  kAscii,
  kBinaryLittleEndian,
};

struct PlyPoint
{
  float x, y, z, intensity;
};

/// Writes the points; throws std::runtime_error naming the file when it cannot be written.
void write_ply(const std::string & path, const std::vector<PlyPoint> & points, PlyFormat format);
/// Convenience: the valid pixels of an organised cloud (CV_32FC4), or scan samples.
void write_ply(const std::string & path, const cv::Mat & organised_cloud, PlyFormat format);
void write_ply(const std::string & path, const std::vector<ScanPoint> & points, PlyFormat format);
/// Reads a file written by write_ply (vertex x y z [intensity] float, ascii or binary LE).
/// Throws std::runtime_error naming the file and the problem.
std::vector<PlyPoint> read_ply(const std::string & path);

}  // namespace mantis_scanner
