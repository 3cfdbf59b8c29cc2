#include <gtest/gtest.h>
#include <unistd.h>

#include <cmath>
#include <numbers>

#include "pipeline/core/camera.h"
#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "pipeline/core/labels.h"
#include "pipeline/core/pose.h"
#include "pipeline/core/progress.h"
#include "tests/support/temp_dir.h"

namespace semexp {
namespace {

using semexp::testing::ReadText;
using semexp::testing::TempDir;
using semexp::testing::WriteText;

TEST(Camera, FovAndIntrinsicsAgree) {
  const PinholeCamera c = PinholeCamera::FromHorizontalFov(640, 480, std::numbers::pi / 3);
  EXPECT_NEAR(c.fx, 554.256258, 1e-6);  // 320 / tan(30°)
  EXPECT_DOUBLE_EQ(c.fx, PinholeCamera().fx);
  EXPECT_NEAR(c.HorizontalFov(), std::numbers::pi / 3, 1e-12);
  EXPECT_NEAR(c.VerticalFov() * 180 / std::numbers::pi, 46.8264, 1e-3);
  const Eigen::Vector3d p = c.Backproject(100, 50, 2.5);
  EXPECT_NEAR(p.x(), (100 - 320) * 2.5 / c.fx, 1e-12);
  EXPECT_TRUE(c.Project(p).isApprox(Eigen::Vector2d(100, 50)));
}

TEST(Camera, CheckNamesTheField) {
  PinholeCamera c;
  c.fx = 0;
  try {
    c.Check("flight.yaml");
    FAIL();
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()).rfind("flight.yaml: camera.fx: expected a finite value > 0", 0),
              0U);
  }
}

TEST(Pose, CameraFromYawLooksAlongTheHeading) {
  for (double yaw : {0.0, std::numbers::pi / 2, std::numbers::pi, -0.7}) {
    const Transform T_W_C = CameraFromYaw({1, 2, 3}, yaw);
    const Eigen::Vector3d forward = T_W_C.linear() * Eigen::Vector3d::UnitZ();
    const Eigen::Vector3d down = T_W_C.linear() * Eigen::Vector3d::UnitY();
    EXPECT_TRUE(forward.isApprox(Eigen::Vector3d(std::cos(yaw), std::sin(yaw), 0)));
    EXPECT_TRUE(down.isApprox(-Eigen::Vector3d::UnitZ()));
    EXPECT_TRUE(T_W_C.translation().isApprox(Eigen::Vector3d(1, 2, 3)));
  }
}

TEST(Labels, Ade20kHas150ClassesWithColours) {
  const LabelSet set = LabelSet::LoadNamed("ade20k150");
  EXPECT_EQ(set.size(), 150U);
  EXPECT_EQ(set.Find("person"), 12);
  EXPECT_EQ(set.at(0).name, "wall");
  EXPECT_EQ(set.at(12).color, (Rgb{150, 5, 61}));
  EXPECT_FALSE(set.Find("unicorn").has_value());
}

TEST(Labels, BadCsvNamesLineAndColumn) {
  TempDir dir;
  WriteText(dir / "l.csv", "id,name,r,g,b\n0,wall,1,2,3\n1,floor,1,300,3\n");
  try {
    LabelSet::Load(dir / "l.csv");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("l.csv: line 3 rgb: expected an integer in 0..255"),
              std::string::npos);
  }
}

TEST(Fs, Sha256MatchesKnownVectors) {
  EXPECT_EQ(Sha256("abc"), "ba7816bf8f01cfea414140de5dae2223b00361a396177a9cb410ff61f20015ad");
  EXPECT_EQ(Sha256(""), "e3b0c44298fc1c149afbf4c8996fb92427ae41e4649b934ca495991b7852b855");
  TempDir dir;
  WriteText(dir / "a", "abc");
  EXPECT_EQ(Sha256File(dir / "a"), Sha256("abc"));
}

TEST(Fs, AtomicWriteLeavesNoTemporary) {
  TempDir dir;
  WriteFileAtomic(dir / "x.txt", "hello");
  WriteFileAtomic(dir / "x.txt", "world");
  EXPECT_EQ(ReadText(dir / "x.txt"), "world");
  size_t files = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++files;
  EXPECT_EQ(files, 1U);
  EXPECT_THROW(WriteFileAtomic(dir / "missing" / "x.txt", "a"), Error);
}

TEST(Fs, StagingDirPublishesOnlyOnCommit) {
  TempDir dir;
  const fs::path target = dir / "flight";
  WriteText(target / "old.txt", "previous");
  {
    StagingDir staging(target);
    WriteText(staging.path() / "new.txt", "half");
    // Not committed: an exception or kill leaves the previous output as it was.
  }
  EXPECT_EQ(ReadText(target / "old.txt"), "previous");
  EXPECT_FALSE(fs::exists(target / "new.txt"));
  {
    StagingDir staging(target);
    WriteText(staging.path() / "new.txt", "done");
    staging.Commit();
  }
  EXPECT_FALSE(fs::exists(target / "old.txt"));
  EXPECT_EQ(ReadText(target / "new.txt"), "done");
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1U);  // no staging leftovers
}

TEST(Fs, OneStagingNameForFilesAndDirectories) {
  const std::string pid = std::to_string(::getpid());
  EXPECT_EQ(StagingName("run/map/explore_final.ot"),
            fs::path("run/map/.explore_final.ot.tmp-" + pid));
  EXPECT_EQ(StagingName("x.txt"), fs::path(".x.txt.tmp-" + pid));
  EXPECT_TRUE(IsStagingName(".flight.tmp-12"));
  EXPECT_TRUE(IsStagingName(".map.tmp-12.old"));
  EXPECT_FALSE(IsStagingName("map.ot"));
  EXPECT_TRUE(IsOwnStagingName(StagingName("run/map").filename().string()));
  EXPECT_FALSE(IsOwnStagingName(StagingName("run/map").filename().string() + ".old"));
  std::string other_process = ".map.tmp-";
  other_process += std::to_string(::getpid() + 1);
  EXPECT_FALSE(IsOwnStagingName(other_process));
  EXPECT_EQ(PublishedPath("run/.map.tmp-123/map.ot"), "run/map/map.ot");
  EXPECT_EQ(PublishedPath("run/map/.explore_final.ot.tmp-9"), "run/map/explore_final.ot");
  EXPECT_EQ(PublishedPath("run/map/map.ot"), "run/map/map.ot");

  TempDir dir;
  StagingDir staged_dir(dir / "flight");
  EXPECT_EQ(staged_dir.path(), StagingName(dir / "flight"));
}

TEST(Fs, StagingFilePublishesOnlyOnCommit) {
  TempDir dir;
  const fs::path target = dir / "map.ot";
  WriteText(target, "previous");
  {
    StagingFile staging(target);
    EXPECT_EQ(staging.path(), StagingName(target));
    WriteText(staging.path(), "half");
  }
  EXPECT_EQ(ReadText(target), "previous");
  {
    StagingFile staging(target);
    WriteText(staging.path(), "done");
    staging.Commit();
  }
  EXPECT_EQ(ReadText(target), "done");
  size_t entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir.path())) ++entries;
  EXPECT_EQ(entries, 1U);  // no staging leftovers
  StagingFile missing(dir / "never_written");
  EXPECT_THROW(missing.Commit(), Error);
}

TEST(Fs, UnwritableDirectoryIsAnError) {
  TempDir dir;
  WriteText(dir / "file", "x");
  try {
    EnsureWritableDir(dir / "file" / "run");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("file/run: cannot create directory"), std::string::npos);
  }
}

TEST(Progress, DrawsOnlyWhenAskedAndEndsOnTheTotal) {
  ::testing::internal::CaptureStderr();
  {
    Progress quiet("quiet", 3, ProgressMode::kNever);
    quiet.Tick(3);
  }
  EXPECT_EQ(::testing::internal::GetCapturedStderr(), "");
  ::testing::internal::CaptureStderr();
  {
    Progress shown("fuse", 3, ProgressMode::kAlways);
    for (int i = 0; i < 3; ++i) shown.Tick();
  }
  const std::string out = ::testing::internal::GetCapturedStderr();
  EXPECT_NE(out.find("fuse ["), std::string::npos);
  EXPECT_NE(out.find("3/3"), std::string::npos);
  EXPECT_EQ(out.find("3/3"), out.rfind("3/3"));  // the final state drawn once
  EXPECT_EQ(out.back(), '\n');
  EXPECT_THROW(ParseProgressMode("sometimes"), UsageError);
}

}  // namespace
}  // namespace semexp
