// Copyright 2026 Mantis developers. Apache-2.0.
// The scanner library on the simulator's line-laser sweeps of an office desk: accuracy
// against ground truth with the true laser geometry, and the cost of skipping calibration.
#include <gtest/gtest.h>

#include "desk_scan.hpp"
#include "mantis_sim/world_yaml.hpp"

using mantis_system_tests::DeskScanOptions;
using mantis_system_tests::PlaneSource;

TEST(SimScanner, DeskScanIsAccurateWithTheCalibratedGeometry)
{
  const auto world = mantis_sim::load_world(MANTIS_DEFAULT_WORLD);
  DeskScanOptions o;
  o.frames = 600;
  const auto r = mantis_system_tests::scan_desk(world, 0, o);
  RecordProperty("coverage", std::to_string(r.coverage));
  RecordProperty("median_abs_error_mm", std::to_string(r.median_abs_error_mm));
  std::printf("coverage %.3f median %.3f mm p90 %.3f mm outliers %.4f mug points %d (%d mugs)\n",
    r.coverage, r.median_abs_error_mm, r.p90_abs_error_mm, r.outlier_fraction, r.mug_points,
    r.mugs_in_view);
  EXPECT_GT(r.coverage, 0.5);
  EXPECT_LT(r.median_abs_error_mm, 1.0);
  EXPECT_LT(r.p90_abs_error_mm, 3.0);
  EXPECT_LT(r.outlier_fraction, 0.02);
  if (r.mugs_in_view > 0) {
    EXPECT_GT(r.mug_points, 200 * r.mugs_in_view);
  }

  o.planes = PlaneSource::kNominal;
  const auto u = mantis_system_tests::scan_desk(world, 0, o);
  std::printf("uncalibrated: median %.3f mm p90 %.3f mm\n", u.median_abs_error_mm, u.p90_abs_error_mm);
  EXPECT_GT(u.median_abs_error_mm, 2 * r.median_abs_error_mm);
}
