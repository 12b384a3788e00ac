#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "mission/report.hpp"

namespace {
std::string readAll(const std::filesystem::path& p) {
  std::ifstream in(p, std::ios::binary);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}
}  // namespace

TEST(Report, WritesPage) {
  mission::ReportData d;
  d.title = "t";
  auto dir = std::filesystem::temp_directory_path() / "nbv_report_test";
  auto p = mission::writeReport(dir, d);
  EXPECT_TRUE(std::filesystem::exists(p));
}
