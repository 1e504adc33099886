#include "skytrack/io/atomic_file.hpp"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <sstream>

namespace fs = std::filesystem;

namespace skytrack::io {
namespace {

std::string read_all(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(AtomicFile, ReplacesTheWholeFileAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / ("skytrack_atomic_" + std::to_string(::getpid()));
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path f = dir / "summary.json";
  ASSERT_TRUE(write_file_atomic(f.string(), "{\"a\": 1}\n"));
  EXPECT_EQ(read_all(f), "{\"a\": 1}\n");
  ASSERT_TRUE(write_file_atomic(f.string(), "{}\n"));
  EXPECT_EQ(read_all(f), "{}\n");
  int entries = 0;
  for (const auto& e : fs::directory_iterator(dir)) {
    (void)e;
    ++entries;
  }
  EXPECT_EQ(entries, 1);
  fs::remove_all(dir);
}

TEST(AtomicFile, AFolderThatCannotBeWrittenIsAnErrorNamingThePath) {
  const auto st = write_file_atomic("/nonexistent-skytrack-dir/summary.json", "x");
  ASSERT_FALSE(st);
  EXPECT_NE(st.error().message.find("/nonexistent-skytrack-dir/summary.json"), std::string::npos);
}

}  // namespace
}  // namespace skytrack::io
