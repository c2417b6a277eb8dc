// The shipped models (config/models) reproduce the evaluation figures of their manifest: the
// small fixed scene set named there (definition file, seed, scene count) is regenerated through
// the simulator, scanner and fusion code, every shipped detector runs on it, and AP and max F1
// per class and detector must match the manifest within kTolerance. Scene generation and the
// detectors are deterministic (seeded noise, iteration-bounded MRF), so the tolerance only absorbs
// floating-point differences between builds.
#include <algorithm>
#include <filesystem>
#include <map>
#include <string>

#include <gtest/gtest.h>

#include "mantis_detection/model_set.hpp"
#include "mantis_detection/scene_dataset.hpp"
#include "mantis_detection/sim_dataset.hpp"

using namespace mantis::detection;

namespace
{
constexpr double kTolerance = 0.02;
}

TEST(ShippedModels, ReproduceManifestFigures)
{
  const std::string root = MANTIS_DETECTION_WORKSPACE_ROOT;
  const std::string dir = root + "/config/models";
  ASSERT_TRUE(std::filesystem::exists(dir + "/manifest.yaml")) << dir;
  const ModelSet models = ModelSet::load(dir);
  const ModelManifest & man = models.manifest();
  ASSERT_FALSE(man.figures.empty()) << "manifest has no evaluation figures";
  ASSERT_FALSE(man.figures_definition_file.empty());
  ASSERT_GT(man.figures_scenes, 0);
  for (const auto & c : {"mug", "cup", "stapler"}) {
    EXPECT_NE(std::find(models.classes().begin(), models.classes().end(), c), models.classes().end()) << c;
  }
  DatasetDefinition def = load_dataset_definition(root + "/" + man.figures_definition_file);
  def.params.seed = man.figures_seed;
  def.params.scenes = man.figures_scenes;
  ASSERT_EQ(def.params.frames, man.figures_frames);
  ASSERT_EQ(def.params.world_offices, man.figures_world_offices);
  std::vector<SceneRecord> scenes;
  for (int i = 0; i < def.params.scenes; ++i) {
    scenes.push_back(generate_sim_scene(def.params, i));
  }
  const auto gt = ground_truth_of(scenes);
  std::map<std::string, std::map<std::string, ClassEvaluation>> results;
  for (const auto & det : ModelSet::detector_names()) {
    ASSERT_TRUE(models.has(det)) << det;
    results[det] = evaluate(detect_scenes(models, scenes, det), gt);
  }
  for (const auto & f : man.figures) {
    const auto & r = results[f.detector][f.class_name];
    EXPECT_NEAR(r.average_precision, f.ap, kTolerance) << f.class_name << " " << f.detector << " AP";
    EXPECT_NEAR(r.max_f1, f.max_f1, kTolerance) << f.class_name << " " << f.detector << " max F1";
  }
}
