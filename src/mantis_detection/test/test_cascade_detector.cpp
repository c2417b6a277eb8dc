// Sliding-window cascades on synthetic mug scenes: the depth cascade finds the mugs (they stand out
// in depth), the AND of depth and reflectance cascades keeps only windows both accept (never more
// detections than the depth cascade's accepted windows), and scenes without the modality are
// rejected with a clear error.
#include <cstdio>
#include <string>

#include <gtest/gtest.h>

#include "mantis_detection/cascade_detector.hpp"
#include "mantis_detection/synthetic.hpp"

using namespace mantis::detection;

namespace
{

std::vector<SceneRecord> scenes(int n, std::uint64_t seed0, int first_id)
{
  std::vector<SceneRecord> out;
  for (int i = 0; i < n; ++i) {
    SyntheticSceneParams p;
    p.seed = seed0 + static_cast<std::uint64_t>(i);
    const SyntheticScene s = render_mug_scene(p);
    SceneRecord r;
    r.id = first_id + i;
    r.image = s.image;
    r.depth = s.depth;
    s.image.convertTo(r.reflectance, CV_32F);  // stands in for the laser reflectance
    r.intrinsics = CameraIntrinsics{s.fx, s.fy, p.size.width / 2.0, p.size.height / 2.0};
    for (const auto & b : s.mugs) {
      r.labels.push_back(SceneLabel{"mug", b, 0.0, false, false});
    }
    out.push_back(std::move(r));
  }
  return out;
}

}  // namespace

TEST(CascadeDetector, DepthCascadeFindsMugs)
{
  const auto train = scenes(16, 300, 0);
  const auto test = scenes(8, 700, 100);
  CascadeDetectorParams p;
  p.class_name = "mug";
  p.seed = 3;
  const CascadeDetector cd = CascadeDetector::train(train, CascadeModality::kDepth, p);
  ASSERT_GT(cd.cascade().num_stages(), 0);
  std::vector<Detection> dets;
  for (const auto & s : test) {
    for (auto d : cd.detect(s)) {
      d.image_id = s.id;
      dets.push_back(d);
    }
  }
  const auto ev = evaluate_class(dets, ground_truth_of(test), "mug");
  std::printf("depth cascade: AP %.3f, max F1 %.3f, %zu detections\n", ev.average_precision, ev.max_f1, dets.size());
  EXPECT_GT(ev.average_precision, 0.5);
  EXPECT_GT(ev.max_f1, 0.5);
}

TEST(CascadeDetector, CombinedIsTheAndOfBoth)
{
  const auto train = scenes(12, 900, 0);
  const auto test = scenes(3, 1200, 50);
  CascadeDetectorParams p;
  p.class_name = "mug";
  p.keep_last_stages = 0;  // only windows every stage accepts
  const CascadeDetector cd = CascadeDetector::train(train, CascadeModality::kDepth, p);
  p.seed = 2;
  const CascadeDetector cr = CascadeDetector::train(train, CascadeModality::kReflectance, p);
  std::size_t total_both = 0;
  for (const auto & s : test) {
    long long evaluated = 0;
    const auto both = CascadeDetector::detect_and(cd, cr, s, &evaluated);
    const auto depth_only = cd.detect(s);
    EXPECT_GT(evaluated, 0);
    total_both += both.size();
    // Every AND detection is accepted by the depth cascade alone, so some depth detection
    // overlaps it (NMS keeps the best of each overlapping group).
    for (const auto & d : both) {
      double best = 0.0;
      for (const auto & e : depth_only) {
        best = std::max(best, iou(d.box, e.box));
      }
      EXPECT_GT(best, 0.3);
      // Accepted by all stages of both cascades.
      EXPECT_GE(d.score, cd.cascade().num_stages() + cr.cascade().num_stages());
    }
  }
  EXPECT_GT(total_both, 0u);
  SceneRecord no_reflectance = test[0];
  no_reflectance.reflectance = cv::Mat();
  EXPECT_THROW(cr.detect(no_reflectance), std::invalid_argument);
}
