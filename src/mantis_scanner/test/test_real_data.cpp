// Proofs on real data from /work/shared/data (skipped when it is absent). The synthetic tests in
// the other files are the main correctness tests.
#include <mantis_scanner/calibration.hpp>
#include <mantis_scanner/stripe.hpp>

#include <gtest/gtest.h>
#include <opencv2/imgcodecs.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <limits>

using namespace mantis_scanner;
namespace fs = std::filesystem;

namespace
{

const fs::path kData = MANTIS_SHARED_DATA_DIR;

#define REQUIRE_DATA(sub) \
  if (!fs::is_directory(kData / (sub))) { \
    GTEST_SKIP() << "real data folder " << (kData / (sub)).string() << " is absent"; \
  }

std::vector<std::string> images(const fs::path & dir)
{
  std::vector<std::string> f;
  for (const auto & e : fs::directory_iterator(dir)) {
    if (e.path().extension() == ".jpg" || e.path().extension() == ".png") {
      f.push_back(e.path().string());
    }
  }
  std::sort(f.begin(), f.end());
  return f;
}

// The webcam's intrinsics, calibrated once for the tests that need them.
const CameraCalibrationResult & webcam()
{
  static const CameraCalibrationResult r = calibrate_camera(
    images(kData / "laser_line_scanner/camera_calibration"), BoardSpec{8, 6, 0.04});
  return r;
}

struct Label
{
  int row;
  double column;  ///< NaN: no stripe on this row
};

constexpr double kNone = std::numeric_limits<double>::quiet_NaN();

// Hand-labelled stripe columns (looked at in 10x crops; the label is the centre of the bright
// core), and rows where no stripe is visible.
const std::vector<std::pair<std::string, std::vector<Label>>> kLabels = {
  {"laser_line_scanner/scan_frames/step_num1.jpg",
    {{20, 257.0}, {80, 258.0}, {100, 258.5}, {140, 259.0}, {195, 363.5}, {250, 364.5}, {300, 369.0},
      {350, 367.5}, {400, 409.0}, {435, kNone}, {436, kNone}}},
  {"laser_line_scanner/scan_frames/step_num281.jpg",
    {{150, 259.5}, {175, 259.5}, {210, 363.0}, {225, 367.0}, {280, 358.0}, {330, 360.0}, {380, 390.0},
      {420, 426.5}, {470, 382.0}}},
  {"laser_line_scanner/laser_calibration/Image11.jpg",
    {{50, 207.5}, {150, 214.5}, {250, 221.5}, {350, 228.0}, {400, 231.0}, {420, kNone}, {440, kNone},
      {460, kNone}, {475, kNone}}},
};

}  // namespace

TEST(RealData, WebcamIntrinsicsMatchOpenCvFigures)
{
  REQUIRE_DATA("laser_line_scanner/camera_calibration");
  const CameraCalibrationResult & r = webcam();
  std::printf("webcam: fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f px (%zu images)\n", r.info.fx(), r.info.fy(),
    r.info.cx(), r.info.cy(), r.rms_px, r.used_images.size());
  EXPECT_EQ(r.used_images.size(), 27u);
  EXPECT_NEAR(r.info.fx(), 620.26, 0.002 * 620.26);
  EXPECT_NEAR(r.info.fy(), 618.60, 0.002 * 618.60);
  EXPECT_NEAR(r.info.cx(), 322.95, 0.002 * 322.95);
  EXPECT_NEAR(r.info.cy(), 239.42, 0.002 * 239.42);
  EXPECT_LE(r.rms_px, 0.2);
}

TEST(RealData, OpenCvSampleWithFixedAspectRatioMatchesShippedResult)
{
  REQUIRE_DATA("opencv_calibration");
  CameraCalibrationOptions o;
  o.fix_aspect_ratio = true;
  const CameraCalibrationResult r = calibrate_camera(images(kData / "opencv_calibration"), BoardSpec{9, 6, 0.025}, o);
  std::printf("opencv sample: fx %.3f fy %.3f cx %.3f cy %.3f rms %.4f px (%zu images)\n", r.info.fx(), r.info.fy(),
    r.info.cx(), r.info.cy(), r.rms_px, r.used_images.size());
  EXPECT_DOUBLE_EQ(r.info.fx(), r.info.fy());
  EXPECT_NEAR(r.info.fx(), 535.92, 0.002 * 535.92);
  EXPECT_NEAR(r.info.cx(), 342.28, 0.002 * 342.28);
  EXPECT_NEAR(r.info.cy(), 235.57, 0.002 * 235.57);
  EXPECT_NEAR(r.rms_px, 0.39, 0.03);
}

TEST(RealData, LaserPlaneFromBoardImagesHasSubMillimetreResidual)
{
  REQUIRE_DATA("laser_line_scanner/laser_calibration");
  REQUIRE_DATA("laser_line_scanner/camera_calibration");
  const CameraModel cam(webcam().info);
  const LaserCalibrationResult r = calibrate_laser_plane(cam, images(kData / "laser_line_scanner/laser_calibration"),
      BoardSpec{8, 6, 0.04});
  const Plane p = r.fit.plane;
  std::printf("laser plane: n [%.5f %.5f %.5f] d %.5f m, rms %.4f mm, %zu of %zu points\n", p.normal.x(),
    p.normal.y(), p.normal.z(), p.d, 1e3 * r.fit.rms_m, r.fit.inliers, r.fit.total);
  EXPECT_LE(r.fit.rms_m, 0.6e-3);
  EXPECT_GE(r.fit.inliers, 1000u);
  EXPECT_GT(p.d, 0.0);
  // A vertical laser sheet beside the camera: the normal is mostly horizontal.
  EXPECT_LT(std::abs(p.normal.y()), 0.3);
}

TEST(RealData, StripeMatchesHandLabelsWithinTwoPixels)
{
  REQUIRE_DATA("laser_line_scanner/scan_frames");
  const StripeExtractor ex;
  int checked = 0;
  for (const auto & [file, labels] : kLabels) {
    const cv::Mat img = cv::imread((kData / file).string());
    ASSERT_FALSE(img.empty()) << file;
    const StripeProfile p = ex.extract(img);
    for (const Label & l : labels) {
      const size_t r = static_cast<size_t>(l.row);
      if (std::isnan(l.column)) {
        EXPECT_FALSE(p.found(l.row)) << file << " row " << l.row << " found at " << p.column[r];
      } else {
        ASSERT_TRUE(p.found(l.row)) << file << " row " << l.row << ": " << to_string(p.status[r]);
        EXPECT_NEAR(p.column[r], l.column, 2.0) << file << " row " << l.row;
      }
      ++checked;
    }
  }
  EXPECT_EQ(checked, 29);
}

TEST(RealData, StripeFoundOnNinetyFivePercentOfVisibleRows)
{
  REQUIRE_DATA("laser_line_scanner/scan_frames");
  // Rows where a person sees exactly one stripe in the frame: all rows but the band where the
  // wall stripe and the top of the object overlap (two stripes: competing peaks by design) and
  // the dark band between the turntable rim and the base, where there is no stripe.
  struct Frame
  {
    const char * file;
    int overlap_begin, overlap_end, dark_begin, dark_end;
  };
  const Frame frames[] = {{"step_num1.jpg", 176, 192, 435, 438}, {"step_num153.jpg", 170, 192, 433, 437},
    {"step_num281.jpg", 184, 200, 435, 440}};
  const StripeExtractor ex;
  for (const Frame & f : frames) {
    const cv::Mat img = cv::imread((kData / "laser_line_scanner/scan_frames" / f.file).string());
    ASSERT_FALSE(img.empty()) << f.file;
    const StripeProfile p = ex.extract(img);
    int visible = 0, found = 0;
    std::string missed;
    for (int v = 0; v < p.rows(); ++v) {
      if ((v >= f.overlap_begin && v < f.overlap_end) || (v >= f.dark_begin && v < f.dark_end)) {
        continue;
      }
      ++visible;
      if (p.found(v)) {
        ++found;
      } else {
        missed.append(" ").append(std::to_string(v)).append(":").append(to_string(p.status[static_cast<size_t>(v)]));
      }
    }
    std::printf("%s: stripe on %d of %d visible rows (%.1f %%); missed%s\n", f.file, found, visible,
      100.0 * found / visible, missed.c_str());
    EXPECT_GE(found, 0.95 * visible) << f.file;
  }
}
