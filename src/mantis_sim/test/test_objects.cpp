#include <gtest/gtest.h>

#include "mantis_sim/objects.hpp"

using mantis_sim::SceneObject;

TEST(Objects, EveryClassBuildsAMeshFromSampledParams)
{
  for (const std::string& cls : mantis_sim::object_classes()) {
    SceneObject o;
    o.id = "x";
    o.object_class = cls;
    o.params = mantis_sim::sample_object_params(cls, 3);
    const mantis_sim::Mesh m = mantis_sim::make_object_mesh(o);
    EXPECT_GT(m.triangles.size(), 1u) << cls;
    EXPECT_EQ(m.triangles.size(), m.triangle_surface.size()) << cls;
    EXPECT_EQ(m.vertices.size(), m.normals.size()) << cls;
    for (const auto& t : m.triangles) {
      for (uint32_t i : t) {
        ASSERT_LT(i, m.vertices.size()) << cls;
      }
    }
    const auto [lo, hi] = m.bounds();
    EXPECT_GE(lo.z(), -1e-6) << cls << " must stand on its base";
    EXPECT_GT(hi.z(), 0.004) << cls;
  }
}

TEST(Objects, MugDimensionsFollowParams)
{
  SceneObject o;
  o.id = "mug";
  o.object_class = "mug";
  o.params = {{"radius", 0.04}, {"height", 0.1}, {"taper", 0.0}, {"handle", 0.0}};
  const auto [lo, hi] = mantis_sim::make_object_mesh(o).bounds();
  EXPECT_NEAR(hi.z(), 0.1, 1e-6);
  EXPECT_NEAR(hi.x(), 0.04, 1e-6);
  EXPECT_NEAR(lo.y(), -0.04, 1e-4);
  o.params["handle"] = 1.0;
  const auto [lo2, hi2] = mantis_sim::make_object_mesh(o).bounds();
  EXPECT_GT(hi2.x(), 0.06);  // the handle sticks out along +x
}

TEST(Objects, SampledParamsAreDeterministicAndVaried)
{
  EXPECT_EQ(mantis_sim::sample_object_params("mug", 5), mantis_sim::sample_object_params("mug", 5));
  EXPECT_NE(mantis_sim::sample_object_params("mug", 5), mantis_sim::sample_object_params("mug", 6));
}

TEST(Objects, OutOfRangeParamNamesObjectAndKey)
{
  SceneObject o;
  o.id = "cup7";
  o.object_class = "paper_cup";
  o.params = {{"height", 3.0}};
  try {
    mantis_sim::make_object_mesh(o);
    FAIL() << "accepted a 3 m cup";
  } catch (const std::invalid_argument& e) {
    EXPECT_NE(std::string(e.what()).find("cup7"), std::string::npos);
    EXPECT_NE(std::string(e.what()).find("params.height"), std::string::npos);
  }
}

TEST(Objects, ClassIdsRoundTrip)
{
  for (const std::string& cls : mantis_sim::object_classes()) {
    EXPECT_EQ(mantis_sim::class_name(mantis_sim::class_id(cls)), cls);
  }
  EXPECT_THROW(mantis_sim::class_id("teapot"), std::invalid_argument);
}
