// semexp-segment end to end on a flight rendered by semexp-simulate: every backend's outputs,
// the synthetic model's numbers on a real rendering, determinism, run.db records, and bad input
// (one-line error naming the file, exit 1 / 2, no partial output, stage run failed).
#include <gtest/gtest.h>

#include <cmath>
#include <functional>
#include <map>

#include "pipeline/core/fs.h"
#include "pipeline/db/database.h"
#include "pipeline/io/image_io.h"
#include "tests/support/run_command.h"

namespace semexp {
namespace {

using testing::CommandResult;
using testing::CountLines;
using testing::ReadText;
using testing::RunStage;
using testing::TempDir;
using testing::WriteText;

// A large wall whose face is the plane x = 4.5 m, and a chair in front of it, off to the side.
const char* kWorld = R"({
  "format": "semexp-world/1", "name": "wall_test", "label_set": "ade20k150",
  "bounds": {"min": [-1, -6, -2], "max": [5, 6, 5]},
  "start": {"position": [0, 0, 1.5]},
  "objects": [
    {"name": "walls", "class": "wall", "parts": [
      {"shape": "box", "size": [0.1, 12, 8], "position": [4.55, 0, 1.5], "color": [200, 200, 190]}]},
    {"name": "chair", "class": "chair", "parts": [
      {"shape": "box", "size": [0.4, 0.4, 0.4], "position": [4.2, 1.5, 1.0], "color": [150, 40, 40]}]}
  ]
})";

// Both frames look along +x, head-on at the wall: from 1 m, then from 4.5 m.
const char* kTrajectory =
    "0.000000 3.5 0 1.5 -0.5 0.5 -0.5 0.5\n"
    "1.000000 0 0 1.5 -0.5 0.5 -0.5 0.5\n";
const char* kNear = "0.000000";
const char* kFar = "1.000000";
constexpr int kWidth = 160;
constexpr int kHeight = 120;

std::map<std::string, std::string> HashesUnder(const fs::path& root) {
  std::map<std::string, std::string> hashes;
  if (!fs::exists(root)) return hashes;
  for (const auto& e : fs::recursive_directory_iterator(root)) {
    if (e.is_regular_file()) hashes[RelativeTo(e.path(), root)] = Sha256File(e.path());
  }
  return hashes;
}

// A run directory holding a simulated flight.
struct Fixture {
  TempDir dir;
  fs::path run = dir / "run";

  Fixture() {
    WriteText(dir / "world.json", kWorld);
    WriteText(dir / "traj.txt", kTrajectory);
    const CommandResult r =
        RunStage("semexp-simulate", "--world " + (dir / "world.json").string() + " --trajectory " +
                                        (dir / "traj.txt").string() + " --run " + run.string() +
                                        " --width 160 --height 120 --quiet");
    EXPECT_EQ(r.exit_code, 0) << r.err;
  }
  CommandResult Segment(const std::string& args) const {
    return RunStage("semexp-segment", "--run " + run.string() + " --quiet " + args);
  }
  fs::path Seg(const std::string& name) const { return run / "segmentation" / name; }
  // The tiny ONNX model (tests/fixtures/onnx/make_tiny_model.py), via Debian's python3-onnx.
  std::string Model(const std::string& name, const std::string& args) const {
    const std::string out = (dir / name).string();
    const std::string cmd = "/usr/bin/python3 " + std::string(SEMEXP_SOURCE_DIR) +
                            "/tests/fixtures/onnx/make_tiny_model.py --out " + out + " " + args;
    EXPECT_EQ(std::system(cmd.c_str()), 0) << cmd;
    return out;
  }
  // The last stage run of semexp-segment: status and error.
  std::pair<std::string, std::string> LastSegmentRun() const {
    db::Database database = db::Database::Open(run / "run.db");
    auto q = database.Prepare(
        "SELECT status, coalesce(error, '') FROM stage_runs WHERE stage = 'segment' "
        "ORDER BY id DESC LIMIT 1");
    if (!q.Step()) return {};
    return {q.Text(0), q.Text(1)};
  }
};

double Unit(uint16_t v) { return v / 65535.0; }

TEST(Segment, HelpListsEveryOptionWithItsDefault) {
  const CommandResult r = RunStage("semexp-segment", "--help");
  ASSERT_EQ(r.exit_code, 0);
  for (const char* expected :
       {"--backend TEXT:{synthetic,onnx,precomputed,none}=synthetic", "--seed UINT=1",
        "--noise-model TEXT=", "data/segmentation/synthetic.yaml", "--input TEXT", "--model TEXT",
        "--input-size INT=473", "--mean FLOAT=[104.007,116.669,122.679] x 3", "--scale FLOAT=1",
        "--channel-order TEXT:{bgr,rgb}=bgr", "--num-classes INT=0",
        "--output TEXT:{logits,probabilities}=logits", "--run TEXT REQUIRED", "--config"}) {
    EXPECT_NE(r.out.find(expected), std::string::npos) << expected << "\n" << r.out;
  }
}

TEST(Segment, SyntheticWritesEveryFrameAndRecordsTheRun) {
  Fixture f;
  const CommandResult r = f.Segment("");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_EQ(r.err, "");
  EXPECT_EQ(ReadText(f.Seg("segmentation.yaml")),
            "format: semexp-segmentation/1\nbackend: synthetic\nlabel_set: ade20k150\n"
            "images: true\ntopk: 3\nframes: 2\n");
  for (const char* ts : {kNear, kFar}) {
    for (const char* suffix : {".label.png", ".conf.png", ".topk_class.png", ".topk_prob.png"}) {
      EXPECT_TRUE(fs::exists(f.Seg(std::string(ts) + suffix))) << ts << suffix;
    }
  }
  db::Database database = db::Database::Open(f.run / "run.db");
  auto run = database.Prepare("SELECT id, status FROM stage_runs WHERE stage = 'segment'");
  ASSERT_TRUE(run.Step());
  EXPECT_EQ(run.Text(1), "ok");
  const int64_t id = run.Int64(0);
  auto artifacts =
      database.Prepare("SELECT role, path, sha256, bytes FROM artifacts WHERE stage_run_id = ?");
  artifacts.Bind(1, id);
  std::map<std::string, int> roles;
  std::vector<std::string> inputs;
  while (artifacts.Step()) {
    const std::string role = artifacts.Text(0);
    const std::string path = artifacts.Text(1);
    const fs::path file = fs::path(path).is_absolute() ? fs::path(path) : f.run / path;
    EXPECT_EQ(artifacts.Text(2), Sha256File(file)) << path;
    EXPECT_EQ(artifacts.Int64(3), static_cast<int64_t>(fs::file_size(file))) << path;
    ++roles[role];
    if (role == "in") inputs.push_back(path);
  }
  EXPECT_EQ(roles["out"], 9);  // 4 images × 2 frames + segmentation.yaml
  for (const char* expected :
       {"flight/flight.yaml", "flight/labels.txt", "flight/depth/0.000000.png",
        "flight/labels/1.000000.png", "synthetic.yaml", "ade20k150.csv"}) {
    bool found = false;
    for (const auto& p : inputs) found = found || p.find(expected) != std::string::npos;
    EXPECT_TRUE(found) << expected;
  }
}

// The default noise model on a rendered wall: confident head-on at 1 m, not at 4.5 m.
TEST(Segment, SyntheticWallIsConfidentNearAndNotFar) {
  Fixture f;
  ASSERT_EQ(f.Segment("").exit_code, 0);
  const ImageU16 near = io::ReadPngGray16(f.Seg(std::string(kNear) + ".conf.png"));
  const ImageU8 near_labels = io::ReadPngGray8(f.Seg(std::string(kNear) + ".label.png"));
  double sum = 0;
  int n = 0;
  for (int y = 4; y < kHeight - 4; ++y) {
    for (int x = 4; x < kWidth - 4; ++x) {
      ASSERT_EQ(near_labels.at(x, y), 1);  // wall, never confused at this confidence
      sum += Unit(near.at(x, y));
      ++n;
    }
  }
  EXPECT_GE(sum / n, 0.9);
  const ImageU16 far = io::ReadPngGray16(f.Seg(std::string(kFar) + ".conf.png"));
  const ImageU8 far_labels = io::ReadPngGray8(f.Seg(std::string(kFar) + ".label.png"));
  int below = 0;
  int labelled = 0;
  for (size_t p = 0; p < far.data.size(); ++p) {
    if (far_labels.data[p] == 0) continue;
    ++labelled;
    below += Unit(far.data[p]) < 0.7 ? 1 : 0;
  }
  EXPECT_GT(below, 0.9 * labelled);
  // Rank 1 of the top-k is the label and confidence.
  const ImageU8 classes = io::ReadPng8(f.Seg(std::string(kFar) + ".topk_class.png"), 3);
  const ImageU16 probs = io::ReadPng16(f.Seg(std::string(kFar) + ".topk_prob.png"), 3);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) {
      ASSERT_EQ(classes.at(x, y, 0), far_labels.at(x, y));
      ASSERT_EQ(probs.at(x, y, 0), far.at(x, y));
      ASSERT_LE(probs.at(x, y, 0) + probs.at(x, y, 1) + probs.at(x, y, 2), 65535);
    }
  }
}

TEST(Segment, SegmentingTwiceGivesByteIdenticalFilesAndTheSeedMatters) {
  Fixture f;
  ASSERT_EQ(f.Segment("").exit_code, 0);
  const auto first = HashesUnder(f.run / "segmentation");
  ASSERT_EQ(f.Segment("").exit_code, 0);
  EXPECT_EQ(HashesUnder(f.run / "segmentation"), first);
  ASSERT_EQ(f.Segment("--seed 2").exit_code, 0);
  const auto other = HashesUnder(f.run / "segmentation");
  const std::string conf = std::string(kFar) + ".conf.png";
  EXPECT_NE(other.at(conf), first.at(conf));
}

// Replaces the flight's colour images by a hand-made one: left half red, right half green.
void PaintRgb(const Fixture& f) {
  ImageU8 rgb(kWidth, kHeight, 3);
  for (int y = 0; y < kHeight; ++y) {
    for (int x = 0; x < kWidth; ++x) rgb.at(x, y, x < kWidth / 2 ? 0 : 1) = 200;
  }
  for (const char* ts : {kNear, kFar}) {
    io::WritePng(f.run / "flight" / "rgb" / (std::string(ts) + ".png"), rgb);
  }
}

TEST(Segment, OnnxGivesTheHandComputedClassesAndProbabilities) {
  Fixture f;
  PaintRgb(f);
  const std::string model = f.Model("tiny.onnx", "--classes 150");
  const CommandResult r = f.Segment("--backend onnx --model " + model + " --input-size 0");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  const ImageU8 labels = io::ReadPngGray8(f.Seg(std::string(kNear) + ".label.png"));
  const ImageU16 conf = io::ReadPngGray16(f.Seg(std::string(kNear) + ".conf.png"));
  // Red in BGR: scores chair = 0.1 · (200 - 122.679), wall = 0.1 · -104.007,
  // floor = 0.1 · -116.669, 147 classes at 0: p(chair) = 0.93944.
  const double e = std::exp(7.7321);
  const double p_chair = e / (e + 147 + std::exp(-10.4007) + std::exp(-11.6669));
  EXPECT_EQ(labels.at(20, 60), 20);
  EXPECT_NEAR(Unit(conf.at(20, 60)), p_chair, 2e-5);
  EXPECT_EQ(labels.at(140, 60), 4);  // green: floor
  EXPECT_NE(ReadText(f.Seg("segmentation.yaml")).find("backend: onnx"), std::string::npos);
  // The model is recorded as an input with its hash.
  db::Database database = db::Database::Open(f.run / "run.db");
  auto q = database.Prepare("SELECT sha256 FROM artifacts WHERE role = 'in' AND path = ?");
  q.Bind(1, model);
  ASSERT_TRUE(q.Step());
  EXPECT_EQ(q.Text(0), Sha256File(model));
  // Same model, same images: same bytes.
  const auto first = HashesUnder(f.run / "segmentation");
  ASSERT_EQ(f.Segment("--backend onnx --model " + model + " --input-size 0").exit_code, 0);
  EXPECT_EQ(HashesUnder(f.run / "segmentation"), first);
}

TEST(Segment, OnnxDefaultPspnetInputSizeRuns) {
  Fixture f;
  PaintRgb(f);
  const std::string model = f.Model("tiny.onnx", "--classes 150");
  ASSERT_EQ(f.Segment("--backend onnx --model " + model).exit_code, 0);
  const ImageU8 labels = io::ReadPngGray8(f.Seg(std::string(kFar) + ".label.png"));
  EXPECT_EQ(labels.width, kWidth);
  EXPECT_EQ(labels.at(10, 10), 20);
  EXPECT_EQ(labels.at(150, 110), 4);
}

// Writes label/conf images for every frame into `dir`: wall at 0.8 left, chair at 0.4 right.
void WritePrecomputed(const fs::path& dir, bool topk) {
  fs::create_directories(dir);
  for (const char* ts : {kNear, kFar}) {
    ImageU8 labels(kWidth, kHeight);
    ImageU16 conf(kWidth, kHeight);
    ImageU8 classes(kWidth, kHeight, 3);
    ImageU16 probs(kWidth, kHeight, 3);
    for (int y = 0; y < kHeight; ++y) {
      for (int x = 0; x < kWidth; ++x) {
        const bool left = x < kWidth / 2;
        labels.at(x, y) = left ? 1 : 20;
        conf.at(x, y) = left ? 52428 : 26214;
        classes.at(x, y, 0) = labels.at(x, y);
        probs.at(x, y, 0) = conf.at(x, y);
        classes.at(x, y, 1) = left ? 15 : 31;
        probs.at(x, y, 1) = left ? 6554 : 19661;
      }
    }
    io::WritePng(dir / (std::string(ts) + ".label.png"), labels);
    io::WritePng(dir / (std::string(ts) + ".conf.png"), conf);
    if (topk) {
      io::WritePng(dir / (std::string(ts) + ".topk_class.png"), classes);
      io::WritePng(dir / (std::string(ts) + ".topk_prob.png"), probs);
    }
  }
}

TEST(Segment, PrecomputedCopiesCheckedImagesFromTheDefaultDirectory) {
  Fixture f;
  WritePrecomputed(f.run / "segmentation_input", false);
  const CommandResult r = f.Segment("--backend precomputed");
  ASSERT_EQ(r.exit_code, 0) << r.err;
  EXPECT_NE(ReadText(f.Seg("segmentation.yaml")).find("topk: 0"), std::string::npos);
  EXPECT_FALSE(fs::exists(f.Seg(std::string(kNear) + ".topk_class.png")));
  const ImageU16 conf = io::ReadPngGray16(f.Seg(std::string(kNear) + ".conf.png"));
  EXPECT_EQ(conf.at(10, 10), 52428);
  EXPECT_EQ(conf.at(150, 10), 26214);
}

TEST(Segment, PrecomputedWithTopkFromAGivenDirectory) {
  Fixture f;
  WritePrecomputed(f.dir / "mine", true);
  ASSERT_EQ(f.Segment("--backend precomputed --input " + (f.dir / "mine").string()).exit_code, 0);
  EXPECT_NE(ReadText(f.Seg("segmentation.yaml")).find("topk: 3"), std::string::npos);
  const ImageU8 classes = io::ReadPng8(f.Seg(std::string(kFar) + ".topk_class.png"), 3);
  EXPECT_EQ(classes.at(150, 10, 1), 31);
}

TEST(Segment, NoneWritesOnlyTheInfoFile) {
  Fixture f;
  ASSERT_EQ(f.Segment("--backend none").exit_code, 0);
  EXPECT_EQ(ReadText(f.Seg("segmentation.yaml")),
            "format: semexp-segmentation/1\nbackend: none\nlabel_set: ade20k150\n"
            "images: false\ntopk: 0\nframes: 2\n");
  EXPECT_EQ(HashesUnder(f.run / "segmentation").size(), 1U);
}

TEST(Segment, ConfigFileSetsOptions) {
  Fixture f;
  WriteText(f.dir / "seg.yaml", "backend: synthetic\nseed: 2\n");
  ASSERT_EQ(f.Segment("--config " + (f.dir / "seg.yaml").string()).exit_code, 0);
  const auto from_config = HashesUnder(f.run / "segmentation");
  ASSERT_EQ(f.Segment("--seed 2").exit_code, 0);
  EXPECT_EQ(HashesUnder(f.run / "segmentation"), from_config);
}

// A bad-input case: how to break the run, the arguments, and what the error must say.
struct BadInput {
  const char* name;
  std::function<std::string(const Fixture&)> setup;  // breaks the run, returns the arguments
  int exit_code;
  const char* file;      // in the error: the file named (empty for usage errors)
  const char* expected;  // in the error
};
void PrintTo(const BadInput& c, std::ostream* os) { *os << c.name; }

std::string Truncate(const fs::path& file) {
  const std::string bytes = ReadText(file);
  WriteText(file, bytes.substr(0, bytes.size() / 2));
  return "";
}

const BadInput kBadInputs[] = {
    {"truncated_depth",
     [](const Fixture& f) { return Truncate(f.run / "flight/depth/1.000000.png"); }, 1,
     "depth/1.000000.png", "not a readable PNG (truncated or corrupt)"},
    {"eight_bit_depth",
     [](const Fixture& f) {
       io::WritePng(f.run / "flight/depth/0.000000.png", ImageU8(kWidth, kHeight, 1, 7));
       return std::string();
     },
     1, "depth/0.000000.png", "bit depth: expected a 16-bit PNG, got 8-bit"},
    {"label_not_in_label_set",
     [](const Fixture& f) {
       io::WritePng(f.run / "flight/labels/0.000000.png", ImageU8(kWidth, kHeight, 1, 200));
       return std::string();
     },
     1, "labels/0.000000.png", "class id + 1 = 200 is not in label set ade20k150"},
    {"no_ground_truth",
     [](const Fixture& f) {
       fs::remove(f.run / "flight/labels.txt");
       return std::string();
     },
     1, "flight/labels.txt", "backend synthetic needs ground-truth labels"},
    {"noise_model_unknown_key",
     [](const Fixture& f) {
       std::string text =
           ReadText(std::string(SEMEXP_SOURCE_DIR) + "/data/segmentation/synthetic.yaml");
       text.replace(text.find("  falloff:"), 10, "  fallof:");
       WriteText(f.dir / "noise.yaml", text);
       return "--noise-model " + (f.dir / "noise.yaml").string();
     },
     1, "noise.yaml", "distance.fallof: unknown key"},
    {"onnx_not_a_model",
     [](const Fixture& f) {
       WriteText(f.dir / "text.onnx", "not a model\n");
       return "--backend onnx --model " + (f.dir / "text.onnx").string();
     },
     1, "text.onnx", "not a readable ONNX model"},
    {"onnx_truncated_model",
     [](const Fixture& f) {
       const std::string model = f.Model("cut.onnx", "--classes 150");
       Truncate(model);
       return "--backend onnx --model " + model;
     },
     1, "cut.onnx", "not a readable ONNX model"},
    {"onnx_missing_model",
     [](const Fixture& f) { return "--backend onnx --model " + (f.dir / "nope.onnx").string(); }, 1,
     "nope.onnx", "file not found"},
    {"onnx_wrong_class_count",
     [](const Fixture& f) {
       return "--backend onnx --model " + f.Model("seven.onnx", "--classes 7");
     },
     1, "seven.onnx", "output: model gives 7 classes, label set ade20k150 has 150"},
    {"onnx_num_classes_not_the_label_sets",
     [](const Fixture& f) {
       return "--backend onnx --num-classes 7 --model " + f.Model("m.onnx", "--classes 150");
     },
     2, "", "--num-classes: is 7 but label set ade20k150 has 150 classes"},
    {"precomputed_wrong_size",
     [](const Fixture& f) {
       WritePrecomputed(f.run / "segmentation_input", false);
       io::WritePng(f.run / "segmentation_input/1.000000.label.png", ImageU8(80, 60));
       return std::string("--backend precomputed");
     },
     1, "segmentation_input/1.000000.label.png", "size: expected 160x120"},
    {"precomputed_eight_bit_confidence",
     [](const Fixture& f) {
       WritePrecomputed(f.run / "segmentation_input", false);
       io::WritePng(f.run / "segmentation_input/0.000000.conf.png", ImageU8(kWidth, kHeight));
       return std::string("--backend precomputed");
     },
     1, "0.000000.conf.png", "bit depth: expected a 16-bit PNG, got 8-bit"},
    {"precomputed_truncated_label",
     [](const Fixture& f) {
       WritePrecomputed(f.run / "segmentation_input", false);
       return Truncate(f.run / "segmentation_input/1.000000.label.png") + "--backend precomputed";
     },
     1, "1.000000.label.png", "not a readable PNG"},
    {"precomputed_missing_frame",
     [](const Fixture& f) {
       WritePrecomputed(f.run / "segmentation_input", false);
       fs::remove(f.run / "segmentation_input/1.000000.conf.png");
       return std::string("--backend precomputed");
     },
     1, "1.000000.conf.png", "file not found"},
    {"precomputed_topk_rank_one_differs",
     [](const Fixture& f) {
       WritePrecomputed(f.run / "segmentation_input", true);
       io::WritePng(f.run / "segmentation_input/0.000000.topk_class.png",
                    ImageU8(kWidth, kHeight, 3, 5));
       return std::string("--backend precomputed");
     },
     1, "0.000000.topk_class.png", "rank 1 must equal the label image"},
    {"precomputed_missing_directory",
     [](const Fixture&) { return std::string("--backend precomputed"); }, 1, "segmentation_input",
     "precomputed segmentation directory not found"},
    {"unknown_backend", [](const Fixture&) { return std::string("--backend pspnet"); }, 2, "",
     "--backend"},
    {"onnx_without_model", [](const Fixture&) { return std::string("--backend onnx"); }, 2, "",
     "--model: is required with --backend onnx"},
    {"model_without_onnx", [](const Fixture&) { return std::string("--model x.onnx"); }, 2, "",
     "--model: is only used with --backend onnx"},
    {"input_without_precomputed", [](const Fixture&) { return std::string("--input d"); }, 2, "",
     "--input: is only used with --backend precomputed"},
    {"two_means", [](const Fixture&) { return std::string("--backend onnx --model m --mean 1,2"); },
     2, "", "--mean"},
    {"zero_scale", [](const Fixture&) { return std::string("--backend onnx --model m --scale 0"); },
     2, "", "--scale: expected a number > 0"},
    {"unknown_channel_order",
     [](const Fixture&) { return std::string("--backend onnx --model m --channel-order bgra"); }, 2,
     "", "--channel-order: bgra not in {bgr,rgb}"},
    {"unknown_output",
     [](const Fixture&) { return std::string("--backend onnx --model m --output softmax"); }, 2, "",
     "--output: softmax not in {logits,probabilities}"},
};

class SegmentBadInput : public ::testing::TestWithParam<BadInput> {};

TEST_P(SegmentBadInput, OneLineErrorNoOutputRunFailed) {
  const BadInput& c = GetParam();
  Fixture f;
  const std::string args = c.setup(f);
  const CommandResult r = f.Segment(args);
  EXPECT_EQ(r.exit_code, c.exit_code) << r.err;
  EXPECT_EQ(CountLines(r.err), 1) << r.err;
  EXPECT_NE(r.err.find(c.file), std::string::npos) << r.err;
  EXPECT_NE(r.err.find(c.expected), std::string::npos) << r.err;
  EXPECT_FALSE(fs::exists(f.run / "segmentation"));
  for (const auto& e : fs::directory_iterator(f.run)) {
    EXPECT_EQ(e.path().filename().string().find(".segmentation.tmp"), std::string::npos);
  }
  const auto [status, error] = f.LastSegmentRun();
  if (c.exit_code == 2 && status.empty()) return;  // option errors stop before the run starts
  EXPECT_EQ(status, "failed");
  EXPECT_NE(error.find(c.expected), std::string::npos) << error;
}

INSTANTIATE_TEST_SUITE_P(Inputs, SegmentBadInput, ::testing::ValuesIn(kBadInputs),
                         [](const ::testing::TestParamInfo<BadInput>& p) {
                           return std::string(p.param.name);
                         });

TEST(Segment, FailedRerunKeepsThePreviousSegmentation) {
  Fixture f;
  ASSERT_EQ(f.Segment("").exit_code, 0);
  const auto before = HashesUnder(f.run / "segmentation");
  Truncate(f.run / "flight/depth/1.000000.png");
  EXPECT_EQ(f.Segment("").exit_code, 1);
  EXPECT_EQ(HashesUnder(f.run / "segmentation"), before);
  EXPECT_EQ(f.LastSegmentRun().first, "failed");
}

}  // namespace
}  // namespace semexp
