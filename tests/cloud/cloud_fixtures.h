#pragma once

// Small annotated clouds shared by the cloud tests.

#include <string>

#include "pipeline/cloud/cloud.h"
#include "pipeline/core/labels.h"

namespace semexp::cloud::fixtures {

inline const LabelSet& Labels() {
  static const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  return labels;
}

// CameraFromYaw(_, 0) as the PCD VIEWPOINT writes it: qw qx qy qz with qw >= 0.
inline const std::string kViewpointQuaternion = "0.5 -0.5 0.5 -0.5";

// Four points, the last one unlabelled; a viewpoint with a translation needing all 17 digits.
inline AnnotatedCloud SampleCloud(bool topk) {
  AnnotatedCloud cloud;
  cloud.T_W_C = CameraFromYaw({1.2345678901234567, -20.5, 0.1}, 0);
  cloud.has_topk = topk;
  const uint32_t labels[] = {1, 3, 150, 0};
  const float confidences[] = {1.0F, 0.25F, 0.123456789F, 0};
  for (int i = 0; i < 4; ++i) {
    AnnotatedPoint p;
    p.p_W = {0.1F * static_cast<float>(i) + 1e-7F, -3.3F, 1e3F / 7};
    p.label = labels[i];
    p.confidence = confidences[i];
    if (topk && p.label != 0) {
      p.label_alt = {p.label % 150 + 1, 42};
      p.confidence_alt = {(1 - p.confidence) * 0.75F, (1 - p.confidence) * 0.25F};
    }
    cloud.points.push_back(p);
  }
  return cloud;
}

// What a full frame gives: width × height points with varied values.
inline AnnotatedCloud FullFrameCloud(int width, int height, bool topk) {
  AnnotatedCloud cloud;
  cloud.T_W_C = CameraFromYaw({0.5, 1.5, 1.2}, 0.3);
  cloud.has_topk = topk;
  cloud.points.resize(static_cast<size_t>(width) * height);
  for (size_t i = 0; i < cloud.points.size(); ++i) {
    AnnotatedPoint& p = cloud.points[i];
    p.p_W = {static_cast<float>(i % 640) * 0.01F, static_cast<float>(i / 640) * 0.01F, 2.5F};
    p.label = static_cast<uint32_t>(i % 151);
    p.confidence = static_cast<float>(i % 1000) / 1000.0F;
    if (topk) {
      p.label_alt = {static_cast<uint32_t>((i + 1) % 151), static_cast<uint32_t>((i + 2) % 151)};
      p.confidence_alt = {p.confidence / 2, p.confidence / 4};
    }
  }
  return cloud;
}

}  // namespace semexp::cloud::fixtures
