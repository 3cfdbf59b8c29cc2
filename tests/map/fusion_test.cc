// Fusion arithmetic against hand-computed sequences.
#include "pipeline/map/fusion.h"

#include <gtest/gtest.h>

namespace semexp::map {
namespace {

TEST(FuseMax, AgreeingObservationsAverageConfidence) {
  uint8_t label = 0;
  float conf = 0;
  FuseMax(label, conf, 5, 0.6F);
  EXPECT_EQ(label, 5);
  EXPECT_FLOAT_EQ(conf, 0.6F);
  FuseMax(label, conf, 5, 0.8F);
  EXPECT_FLOAT_EQ(conf, 0.7F);  // (0.6 + 0.8) / 2
  FuseMax(label, conf, 5, 0.9F);
  EXPECT_FLOAT_EQ(conf, 0.8F);  // (0.7 + 0.9) / 2
}

TEST(FuseMax, DisagreementKeepsTheMoreConfidentTimesPenalty) {
  uint8_t label = 5;
  float conf = 0.7F;
  FuseMax(label, conf, 9, 0.5F);  // weaker: keep 5, 0.7 * 0.9
  EXPECT_EQ(label, 5);
  EXPECT_FLOAT_EQ(conf, 0.63F);
  FuseMax(label, conf, 9, 0.8F);  // stronger: take 9, 0.8 * 0.9
  EXPECT_EQ(label, 9);
  EXPECT_FLOAT_EQ(conf, 0.72F);
}

TEST(FuseMax, TieKeepsTheVoxelsClass) {
  uint8_t label = 3;
  float conf = 0.6F;
  FuseMax(label, conf, 4, 0.6F);
  EXPECT_EQ(label, 3);
  EXPECT_FLOAT_EQ(conf, 0.54F);
}

TEST(FuseMax, RepeatedAgreementSaturatesAtTheObservedConfidence) {
  uint8_t label = 0;
  float conf = 0;
  for (int i = 0; i < 40; ++i) FuseMax(label, conf, 7, i == 0 ? 0.2F : 0.95F);
  EXPECT_NEAR(conf, 0.95F, 1e-6);  // means converge to the observation, never above 1
  FuseMax(label, conf, 0, 1.0F);   // no label: no change
  EXPECT_EQ(label, 7);
}

TEST(FuseBayes, FirstObservationFromUniformPriorIsTheObservation) {
  TopK voxel;
  TopK obs;
  obs.label = {3, 8, 0};
  obs.prob = {0.6F, 0.3F, 0};
  // 4 classes: unlisted mass 0.1 over classes {1, 2} → 0.05 each; prior uniform 0.25.
  FuseBayes(voxel, obs, 4, 1e-6F);
  EXPECT_EQ(voxel.label[0], 3);
  EXPECT_NEAR(voxel.prob[0], 0.6, 1e-6);
  EXPECT_EQ(voxel.label[1], 8);
  EXPECT_NEAR(voxel.prob[1], 0.3, 1e-6);
}

TEST(FuseBayes, HandComputedPosterior) {
  // 5 classes. Voxel: {1: 0.5, 2: 0.3} rest 0.2 over 3 classes → 0.0667 each.
  // Observation: {2: 0.6, 3: 0.2} rest 0.2 over 3 classes → 0.0667 each.
  // Unnormalised: c1 = 0.5 * 0.0667 = 0.03333, c2 = 0.3 * 0.6 = 0.18, c3 = 0.0667 * 0.2 = 0.01333,
  // two others 0.0667^2 = 0.004444 each. Z = 0.23556.
  TopK voxel;
  voxel.label = {1, 2, 0};
  voxel.prob = {0.5F, 0.3F, 0};
  TopK obs;
  obs.label = {2, 3, 0};
  obs.prob = {0.6F, 0.2F, 0};
  FuseBayes(voxel, obs, 5, 1e-6F);
  const double z = 0.5 * (0.2 / 3) + 0.3 * 0.6 + (0.2 / 3) * 0.2 + 2 * (0.2 / 3) * (0.2 / 3);
  EXPECT_EQ(voxel.label[0], 2);
  EXPECT_NEAR(voxel.prob[0], 0.18 / z, 1e-5);
  EXPECT_EQ(voxel.label[1], 1);
  EXPECT_NEAR(voxel.prob[1], 0.5 * (0.2 / 3) / z, 1e-5);
  EXPECT_EQ(voxel.label[2], 3);
  EXPECT_NEAR(voxel.prob[2], (0.2 / 3) * 0.2 / z, 1e-5);
  EXPECT_LE(voxel.Listed(), 1.0F);
}

TEST(FuseBayes, FloorKeepsAClassAliveAfterAZeroObservation) {
  // 3 classes, observation puts all mass on class 2: without the floor class 1 would be gone.
  TopK voxel;
  voxel.label = {1, 2, 0};
  voxel.prob = {0.9F, 0.1F, 0};
  TopK obs;
  obs.label = {2, 0, 0};
  obs.prob = {1.0F, 0, 0};
  FuseBayes(voxel, obs, 3, 0.01F);
  // c1 = 0.9 * 0.01 = 0.009, c2 = 0.1 * 1 = 0.1, c3 = max(0, .01) * .01 = 0.0001.
  const double z = 0.009 + 0.1 + 0.0001;
  EXPECT_EQ(voxel.label[0], 2);
  EXPECT_NEAR(voxel.prob[0], 0.1 / z, 1e-5);
  EXPECT_EQ(voxel.label[1], 1);
  EXPECT_NEAR(voxel.prob[1], 0.009 / z, 1e-5);
}

TEST(FuseBayes, RepeatedObservationsSaturate) {
  TopK voxel;
  TopK obs;
  obs.label = {4, 5, 0};
  obs.prob = {0.7F, 0.2F, 0};
  for (int i = 0; i < 30; ++i) FuseBayes(voxel, obs, 150);
  EXPECT_EQ(voxel.label[0], 4);
  EXPECT_GT(voxel.prob[0], 0.999F);
  EXPECT_LE(voxel.Listed(), 1.0F + 1e-6F);
}

}  // namespace
}  // namespace semexp::map
