#include "pipeline/map/map_io.h"

#include <gtest/gtest.h>
#include <octomap/ColorOcTree.h>
#include <octomap/OcTree.h>

#include <cstdio>
#include <memory>

#include "pipeline/core/error.h"
#include "pipeline/core/fs.h"
#include "tests/support/temp_dir.h"

namespace semexp::map {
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

}  // namespace
}  // namespace semexp::map
