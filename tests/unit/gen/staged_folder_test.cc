#include "codegen/staged_folder.h"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <string>

namespace amcgen::codegen {
namespace {

namespace fs = std::filesystem;

std::string slurp(const fs::path& p) {
  std::ifstream in(p);
  return std::string(std::istreambuf_iterator<char>(in), {});
}

// A fresh folder for each test, holding the destination "out" and its staging folders.
class StagedFolderTest : public ::testing::Test {
 protected:
  void SetUp() override {
    root_ = fs::temp_directory_path() / ("amcgen_staged_" + std::to_string(::getpid()) + "_" +
                                         ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(root_);
    fs::create_directories(root_);
  }
  void TearDown() override { fs::remove_all(root_); }
  fs::path dest() const { return root_ / "out"; }
  // Everything in root_ but the destination: the staging folders left behind.
  int leftovers() const {
    int n = 0;
    for (const auto& e : fs::directory_iterator(root_)) n += e.path().filename() != "out";
    return n;
  }
  fs::path root_;
};

TEST_F(StagedFolderTest, CommitIntoAnAbsentDestinationMovesTheFolderThere) {
  StagedFolder s(dest().string());
  EXPECT_EQ(fs::path(s.path()).parent_path(), root_);
  std::ofstream(fs::path(s.path()) / "report.json") << "new";
  s.commit(dest().string());
  EXPECT_EQ(slurp(dest() / "report.json"), "new");
  EXPECT_EQ(leftovers(), 0);
}

TEST_F(StagedFolderTest, CommitOverAnExistingFolderReplacesItWhole) {
  fs::create_directories(dest() / "navio2-float32");
  std::ofstream(dest() / "report.json") << "old";
  std::ofstream(dest() / "navio2-float32" / "old_only.h") << "old";
  {
    StagedFolder s(dest().string());
    std::ofstream(fs::path(s.path()) / "report.json") << "new";
    s.commit(dest().string());
  }
  EXPECT_EQ(slurp(dest() / "report.json"), "new");
  EXPECT_FALSE(fs::exists(dest() / "navio2-float32")) << "the old folder's files must not survive";
  EXPECT_EQ(leftovers(), 0) << "neither the staging folder nor the old one may stay beside";
}

TEST_F(StagedFolderTest, ATrailingSeparatorNamesTheSameFolder) {
  std::ofstream((fs::create_directories(dest()), dest() / "report.json")) << "old";
  StagedFolder s(dest().string() + "/");
  EXPECT_EQ(fs::path(s.path()).parent_path(), root_) << "the staging folder goes beside out/, not inside it";
  std::ofstream(fs::path(s.path()) / "report.json") << "new";
  s.commit(dest().string() + "/");
  EXPECT_EQ(slurp(dest() / "report.json"), "new");
  EXPECT_EQ(leftovers(), 0);
}

TEST_F(StagedFolderTest, CommitIntoASubfolderOfThePreviousOutputLeavesTheRestAlone) {
  std::ofstream((fs::create_directories(dest()), dest() / "report.json")) << "passing";
  StagedFolder s(dest().string());
  std::ofstream(fs::path(s.path()) / "report.json") << "failing";
  s.commit((dest() / "failed").string());
  EXPECT_EQ(slurp(dest() / "report.json"), "passing");
  EXPECT_EQ(slurp(dest() / "failed" / "report.json"), "failing");
  EXPECT_EQ(leftovers(), 0);
}

TEST_F(StagedFolderTest, AnUncommittedRunLeavesTheDestinationUntouchedAndRemovesItsStaging) {
  std::ofstream((fs::create_directories(dest()), dest() / "report.json")) << "old";
  {
    StagedFolder s(dest().string());
    std::ofstream(fs::path(s.path()) / "report.json") << "half-written";
  }
  EXPECT_EQ(slurp(dest() / "report.json"), "old");
  EXPECT_EQ(leftovers(), 0);
}

TEST_F(StagedFolderTest, StagingOfADeadProcessIsRemovedAndALiveOnesKept) {
  const pid_t child = ::fork();
  if (child == 0) ::_exit(0);
  ASSERT_GT(child, 0);
  ::waitpid(child, nullptr, 0);  // reaped: no process has this pid now
  const fs::path dead = root_ / (".out.staging-" + std::to_string(child));
  const fs::path live = root_ / ".out.staging-1";  // init runs as long as the machine does
  const fs::path other = root_ / (".other.staging-" + std::to_string(child));
  for (const fs::path& p : {dead, live, other}) fs::create_directories(p / "navio2-float32");
  StagedFolder s(dest().string());
  EXPECT_FALSE(fs::exists(dead));
  EXPECT_TRUE(fs::exists(live));
  EXPECT_TRUE(fs::exists(other)) << "another destination's staging is not ours to remove";
}

}  // namespace
}  // namespace amcgen::codegen
