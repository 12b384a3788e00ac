#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

#include "file_formats/atomic_file.hpp"

namespace fs = std::filesystem;

namespace {

class AtomicFile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("nbv_atomic_test_" + std::string(::testing::UnitTest::GetInstance()->current_test_info()->name()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }

  static std::string read(const fs::path& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::ptrdiff_t filesInDir() const { return std::distance(fs::directory_iterator(dir_), fs::directory_iterator{}); }

  fs::path dir_;
};

}  // namespace

TEST_F(AtomicFile, WritesWholeFileAndLeavesNoTemporary) {
  const fs::path file = dir_ / "summary.json";
  file_formats::writeFileAtomically(file, "{\"a\": 1}\n");
  file_formats::writeFileAtomically(file, "{\"a\": 2}\n");
  EXPECT_EQ(read(file), "{\"a\": 2}\n");
  EXPECT_EQ(filesInDir(), 1);
}

TEST_F(AtomicFile, MissingFolderIsAClearError) {
  try {
    file_formats::writeFileAtomically("/nonexistent-folder/x/summary.json", "x");
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent-folder/x/summary.json"), std::string::npos);
  }
}

TEST_F(AtomicFile, StreamWriterThatThrowsLeavesTheOldFileAndNoTemporary) {
  const fs::path file = dir_ / "trajectory.csv";
  file_formats::writeFileAtomically(file, [](std::ostream& out) { out << "old\n"; });
  EXPECT_THROW(file_formats::writeFileAtomically(file, [](std::ostream& out) {
                 out << "half of a new";
                 throw std::runtime_error("writer failed");
               }),
               std::runtime_error);
  EXPECT_EQ(read(file), "old\n");
  EXPECT_EQ(filesInDir(), 1);
}

TEST_F(AtomicFile, ByNameTheTemporaryKeepsTheExtensionAndIsRenamedIntoPlace) {
  const fs::path file = dir_ / "cloud.pcd";
  fs::path seen;
  file_formats::writeFileAtomicallyByName(file, [&](const fs::path& tmp) {
    seen = tmp;
    std::ofstream(tmp) << "points\n";
  });
  EXPECT_EQ(seen.extension(), ".pcd");  // writers such as PCL pick the format from it
  EXPECT_EQ(seen.parent_path(), dir_);  // the rename stays on one file system
  EXPECT_NE(seen, file);
  EXPECT_EQ(read(file), "points\n");
  EXPECT_EQ(filesInDir(), 1);
}

TEST_F(AtomicFile, ByNameAWriterThatWritesNothingIsAnErrorNamingThePath) {
  const fs::path file = dir_ / "map.bt";
  try {
    file_formats::writeFileAtomicallyByName(file, [](const fs::path&) {});
    FAIL() << "no error";
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find(file.string()), std::string::npos) << e.what();
  }
  EXPECT_FALSE(fs::exists(file));
}
