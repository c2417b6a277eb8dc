// Copyright 2026 Mantis developers. Apache-2.0.
// The simulated scanner calibrated like a real one, from rendered checkerboards only (the
// simulator's lens, depth and laser planes are never read), then checked on a plain flat board
// at 1.2 m against issue 7's figures: plane-fit residual <= 1 mm away from the image edges and
// absolute depth error <= 2 mm.
#include <gtest/gtest.h>
#include <unistd.h>

#include <cstdio>
#include <filesystem>
#include <memory>

#include "sim_checkerboard.hpp"

namespace ms = mantis_scanner::sim;

namespace
{

ms::CheckerboardCalibrationOptions options(const std::string & tag)
{
  ms::CheckerboardCalibrationOptions o;
  o.work_dir = (std::filesystem::temp_directory_path() /
    ("mantis_simcal_" + tag + "_" + std::to_string(::getpid()))).string();
  o.camera_views = 24;
  o.laser_poses = 9;
  o.every = 3;
  o.progress = [](const std::string & m) {std::printf("%s\n", m.c_str());};
  return o;
}

void print(const char * what, const ms::FlatBoardCheck & b)
{
  std::printf("%s: flat board at 1.2 m, %ld points, plane RMS %.3f mm, mean |error| %.3f mm, "
    "p95 %.3f mm\n", what, b.points, b.plane_rms_mm, b.mean_abs_error_mm, b.p95_abs_error_mm);
}

}  // namespace

// The whole chain, run once for the suite: intrinsics from 24 rendered board views, then the
// laser stage from sweeps over boards at nine poses with those intrinsics.
class SimCheckerboardCalibration : public ::testing::Test
{
protected:
  static void SetUpTestSuite()
  {
    ms::CheckerboardCalibrationOptions o = options("chain");
    chain_ = std::make_unique<ms::CheckerboardCalibration>(ms::calibrate_from_checkerboards(o));
    std::filesystem::remove_all(o.work_dir);
  }
  static void TearDownTestSuite() {chain_.reset();}

  static std::unique_ptr<ms::CheckerboardCalibration> chain_;
};

std::unique_ptr<ms::CheckerboardCalibration> SimCheckerboardCalibration::chain_;

// The simulator's lens: fx = fy = 525, cx 319.5, cy 239.5, k1 -0.04, k2 0.02. Boards are
// rendered with pixel-area integration (3 x 3 supersampling), which brings the corner noise to
// what real webcams give (RMS ~0.13 px; the real camera of ../shared/data: 0.14 px).
TEST_F(SimCheckerboardCalibration, CameraIntrinsicsFromRenderedBoards)
{
  const ms::CheckerboardCalibration & cal = *chain_;
  std::printf("camera: fx %.3f fy %.3f cx %.3f cy %.3f, RMS %.3f px from %d images\n",
    cal.camera.fx(), cal.camera.fy(), cal.camera.cx(), cal.camera.cy(), cal.camera_rms_px,
    cal.camera_images_used);
  EXPECT_GE(cal.camera_images_used, 20);
  EXPECT_LT(cal.camera_rms_px, 0.2);
  EXPECT_NEAR(cal.camera.fx(), 525.0, 525.0 * 0.0015);
  EXPECT_NEAR(cal.camera.fy(), 525.0, 525.0 * 0.0015);
  EXPECT_NEAR(cal.camera.cx(), 319.5, 1.0);
  EXPECT_NEAR(cal.camera.cy(), 239.5, 1.0);
}

// Issue 7's proof, end to end: everything calibrated from simulated checkerboard sweeps.
TEST_F(SimCheckerboardCalibration, FullChainFromBoardsMeasuresAFlatBoard)
{
  const ms::CheckerboardCalibration & cal = *chain_;
  EXPECT_GE(cal.planes, 100);
  EXPECT_LT(cal.plane_rms_mm, 0.5);
  EXPECT_LT(cal.axis_rms_mm, 1.5);
  const ms::FlatBoardCheck board = ms::check_flat_board(cal.camera, cal.stage, 1.2);
  print("camera and laser from checkerboards", board);
  EXPECT_GT(board.points, 20000);
  EXPECT_LE(board.mean_abs_error_mm, 2.0);
  EXPECT_LE(board.plane_rms_mm, 1.0);
}

// The laser stage alone, with the camera file the driver loads (as `mantis scanner
// calibrate-laser --camera camera.yaml` does on the real scanner), against the shipped files.
TEST_F(SimCheckerboardCalibration, LaserStageFromBoardSweepsWithTheShippedCamera)
{
  ms::CheckerboardCalibrationOptions o = options("laser");
  o.camera = mantis_scanner::load_camera_info(MANTIS_TEST_CONFIG_DIR "/scanner/sim_camera.yaml");
  const ms::CheckerboardCalibration cal = ms::calibrate_from_checkerboards(o);
  std::filesystem::remove_all(o.work_dir);
  EXPECT_GE(cal.planes, 100);
  EXPECT_LT(cal.plane_rms_mm, 0.5);
  EXPECT_LT(cal.axis_rms_mm, 1.5);

  const ms::FlatBoardCheck board = ms::check_flat_board(cal.camera, cal.stage, 1.2);
  print("laser from checkerboards, shipped camera", board);
  EXPECT_GT(board.points, 20000);
  EXPECT_LE(board.mean_abs_error_mm, 2.0);
  EXPECT_LE(board.plane_rms_mm, 1.0);
  // The plane residual is the stripe extraction's, whatever the calibration: the shipped files
  // give the same.
  const auto shipped = ms::check_flat_board(o.camera.value(),
    mantis_scanner::load_laser_calibration(MANTIS_TEST_CONFIG_DIR "/scanner/sim_laser.yaml"), 1.2);
  print("shipped files", shipped);
  EXPECT_LE(shipped.plane_rms_mm, 1.0);
  EXPECT_NEAR(board.plane_rms_mm, shipped.plane_rms_mm, 0.1);
}
