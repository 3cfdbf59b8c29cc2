#include "pipeline/io/map_io.h"

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <cstring>
#include <memory>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "tests/support/temp_dir.h"

namespace semexp::map {

using namespace semexp::io;  // the file formats under test
namespace {

using semexp::testing::TempDir;

SemanticOcTree SmallTree() {
  SemanticOcTree tree(0.2);
  for (int i = 0; i < 20; ++i) {
    auto* n = tree.updateNode(octomap::point3d(0.1F * i, 0.3F, 0.5F), true);
    n->label = static_cast<uint8_t>(1 + i % 4);
    n->confidence = 0.05F * i;
    n->visits = static_cast<uint16_t>(i);
    tree.updateNode(octomap::point3d(0.1F * i, -1.0F, 0.5F), false);
  }
  auto* with_topk = tree.search(octomap::point3d(0.0F, 0.3F, 0.5F));
  TopK& t = tree.MutableTopK(*with_topk);
  t.label = {1, 2, 3};
  t.prob = {0.5F, 0.25F, 0.125F};
  return tree;
}

TEST(MapIo, SemanticTreeRoundTripsExactly) {
  TempDir dir;
  const SemanticOcTree tree = SmallTree();
  WriteSemanticTree(tree, dir / "map.ot");
  const auto read = ReadSemanticTree(dir / "map.ot");
  ASSERT_EQ(read->size(), tree.size());
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    const SemanticOcTreeNode* n = read->search(it.getKey(), it.getDepth());
    ASSERT_NE(n, nullptr);
    EXPECT_EQ(n->getLogOdds(), it->getLogOdds());
    EXPECT_EQ(n->label, it->label);
    EXPECT_EQ(n->visits, it->visits);
    EXPECT_EQ(n->confidence, it->confidence);
    const TopK* a = tree.FindTopK(*it);
    const TopK* b = read->FindTopK(*n);
    ASSERT_EQ(a == nullptr, b == nullptr);
    if (a != nullptr) {
      EXPECT_EQ(*a, *b);
    }
  }
  // Writing what was read gives the same bytes.
  WriteSemanticTree(*read, dir / "again.ot");
  EXPECT_EQ(Sha256File(dir / "map.ot"), Sha256File(dir / "again.ot"));
}

TEST(MapIo, FreshProcessReadsTheRegisteredType) {
  TempDir dir;
  WriteSemanticTree(SmallTree(), dir / "map.ot");
  const std::string cmd = std::string(SEMEXP_READ_TREE_TYPE) + " " + (dir / "map.ot").string() +
                          " > " + (dir / "out.txt").string();
  ASSERT_EQ(std::system(cmd.c_str()), 0);
  EXPECT_EQ(testing::ReadText(dir / "out.txt").rfind("SemanticOcTree ", 0), 0U);
  EXPECT_NE(testing::ReadText(dir / "out.txt").find(" semantic"), std::string::npos);
}

TEST(MapIo, OccupancyAndColourTreesKeepOccupancy) {
  TempDir dir;
  const SemanticOcTree tree = SmallTree();
  WriteOccupancyBinary(tree, dir / "map.bt");
  octomap::OcTree bt(0.1);
  ASSERT_TRUE(bt.readBinary((dir / "map.bt").string()));
  EXPECT_DOUBLE_EQ(bt.getResolution(), 0.2);
  for (int i = 0; i < 20; ++i) {
    const auto* occupied = bt.search(octomap::point3d(0.1F * i, 0.3F, 0.5F));
    ASSERT_NE(occupied, nullptr);
    EXPECT_TRUE(bt.isNodeOccupied(occupied));
    const auto* free = bt.search(octomap::point3d(0.1F * i, -1.0F, 0.5F));
    ASSERT_NE(free, nullptr);
    EXPECT_FALSE(bt.isNodeOccupied(free));
  }
  const LabelSet labels = LabelSet::LoadNamed("ade20k150");
  WriteClassColorTree(tree, labels, dir / "map_color.ot");
  std::unique_ptr<octomap::AbstractOcTree> read(
      octomap::AbstractOcTree::read((dir / "map_color.ot").string()));
  auto* color = dynamic_cast<octomap::ColorOcTree*>(read.get());
  ASSERT_NE(color, nullptr);
  const auto* n = color->search(octomap::point3d(0.1F, 0.3F, 0.5F));  // label 2 → class 1 building
  ASSERT_NE(n, nullptr);
  const Rgb building = labels.at(1).color;
  EXPECT_EQ(n->getColor().r, building[0]);
  EXPECT_EQ(n->getColor().g, building[1]);
  EXPECT_EQ(n->getColor().b, building[2]);
  EXPECT_EQ(n->getLogOdds(), tree.search(octomap::point3d(0.1F, 0.3F, 0.5F))->getLogOdds());
}

TEST(MapIo, BadFilesNameTheProblem) {
  TempDir dir;
  octomap::OcTree other(0.1);
  other.updateNode(octomap::point3d(0, 0, 0), true);
  other.write((dir / "other.ot").string());
  try {
    ReadSemanticTree(dir / "other.ot");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("id: expected tree type SemanticOcTree, got OcTree"),
              std::string::npos);
  }
  WriteSemanticTree(SmallTree(), dir / "map.ot");
  const std::string bytes = testing::ReadText(dir / "map.ot");
  testing::WriteText(dir / "cut.ot", bytes.substr(0, bytes.size() - 40));
  try {
    ReadSemanticTree(dir / "cut.ot");
    FAIL();
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("cut.ot: data: truncated or corrupt tree data"),
              std::string::npos)
        << e.what();
  }
  EXPECT_THROW(ReadSemanticTree(dir / "missing.ot"), Error);
}

// The header of map.ot up to "data\n" with `res`, then `nodes` (tests/fuzz regressions).
std::string OtBytes(const std::string& res, const std::string& nodes, int size) {
  return "# Octomap OcTree file\n# (comment)\n#\nid SemanticOcTree\nsize " + std::to_string(size) +
         "\nres " + res + "\ndata\n" + nodes;
}
// One node as SemanticOcTree writes it: log-odds, label, visits, confidence, no top-k, children.
std::string OtNode(uint8_t children) {
  std::string b(12, '\0');
  const float value = 0.85F, confidence = 0.5F;
  const uint16_t visits = 1;
  std::memcpy(b.data(), &value, 4);
  b[4] = 4;
  std::memcpy(b.data() + 5, &visits, 2);
  std::memcpy(b.data() + 7, &confidence, 4);
  b += static_cast<char>(children);  // b[11] = 0: no top-k
  return b;
}

void ExpectReadError(const fs::path& path, const std::string& expected) {
  try {
    ReadSemanticTree(path);
    FAIL() << "expected an error";
  } catch (const Error& e) {
    EXPECT_EQ(std::string(e.what()), path.string() + ": " + expected);
  }
}

TEST(MapIo, FuzzRegressions) {
  TempDir dir;
  // 16 single-child levels then a leaf: a voxel at full depth reads.
  std::string chain;
  for (int i = 0; i < 16; ++i) chain += OtNode(0x80);
  testing::WriteText(dir / "d16.ot", OtBytes("0.15", chain + OtNode(0), 17));
  const auto tree = ReadSemanticTree(dir / "d16.ot");
  EXPECT_EQ(tree->size(), 17U);
  EXPECT_EQ(tree->getNumLeafNodes(), 1U);
  // One level more has no key: refused (it used to be read into a tree deeper than OctoMap's).
  testing::WriteText(dir / "d17.ot", OtBytes("0.15", OtNode(0x80) + chain + OtNode(0), 18));
  ExpectReadError(dir / "d17.ot", "data: truncated or corrupt tree data");
  // A resolution that makes point queries overflow OctoMap's int keys (UBSan).
  testing::WriteText(dir / "res.ot", OtBytes("1e-300", OtNode(0), 1));
  ExpectReadError(dir / "res.ot", "res: expected 0.001..10 m, got 0.000000");
  // Truncated inside the children: an Error, and (under LSan, tests/fuzz) no leaked tree.
  testing::WriteText(dir / "cut.ot", OtBytes("0.15", OtNode(0xFF) + OtNode(0xFF), 17));
  ExpectReadError(dir / "cut.ot", "data: truncated or corrupt tree data");
}

}  // namespace
}  // namespace semexp::map
