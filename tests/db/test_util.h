#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <fstream>
#include <string>

#include "pipeline/core/fs.h"
#include "pipeline/db/database.h"

namespace semexp::db::testing_util {

// Each test gets its own empty directory under the test temp dir, removed afterwards.
class DbTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::path(::testing::TempDir()) / ("semexp_db_" + std::string(info->test_suite_name()) +
                                             "_" + info->name() + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override {
    std::error_code ec;
    fs::remove_all(dir_, ec);
  }

  fs::path dir_;  // this test's scratch directory
};

// The single value of a one-row, one-column query.
inline int64_t QueryInt(Database& db, const std::string& sql) {
  Statement stmt = db.Prepare(sql);
  EXPECT_TRUE(stmt.Step()) << sql;
  return stmt.Int64(0);
}

inline std::string QueryText(Database& db, const std::string& sql) {
  Statement stmt = db.Prepare(sql);
  EXPECT_TRUE(stmt.Step()) << sql;
  return stmt.Text(0);
}

inline void WriteText(const fs::path& path, const std::string& text) {
  fs::create_directories(path.parent_path());
  std::ofstream(path, std::ios::binary) << text;
}

}  // namespace semexp::db::testing_util
