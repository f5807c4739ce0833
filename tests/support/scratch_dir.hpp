// A folder of its own for each test, for tests that write files.
//
// ctest runs every test in its own process, two at a time (-j2), so a folder
// named after the suite alone is shared by tests running at once: one test's
// TearDown removed another's files. The folder here is named after the suite,
// the test and the process, made empty on construction and removed on
// destruction.
#pragma once

#include <gtest/gtest.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <string>

namespace tsubu::test {

class ScratchDir {
 public:
  ScratchDir() {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    std::string name = "tsubu_";
    name += info ? std::string(info->test_suite_name()) + "." + info->name() : "test";
    for (char& c : name)
      if (c == '/') c = '_';  // parameterised names
    path_ = std::filesystem::path(::testing::TempDir()) / (name + "." + std::to_string(::getpid()));
    std::filesystem::remove_all(path_);
    std::filesystem::create_directories(path_);
  }
  ~ScratchDir() {
    std::error_code ignored;
    std::filesystem::remove_all(path_, ignored);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;

  const std::filesystem::path& path() const { return path_; }
  // Writes `content` to the file `name` in the folder and returns its path.
  std::string put(const std::string& name, const std::string& content) const {
    std::ofstream(path_ / name, std::ios::binary) << content;
    return (path_ / name).string();
  }

 private:
  std::filesystem::path path_;
};

// A test fixture with a ScratchDir and its put().
class ScratchDirTest : public ::testing::Test {
 protected:
  std::string put(const std::string& name, const std::string& content) const {
    return scratch_.put(name, content);
  }
  ScratchDir scratch_;
};

}  // namespace tsubu::test
