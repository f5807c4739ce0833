// Every input the fuzzers once broke (tests/fuzz/regressions/<format>/) must now end
// in an object or a tsubu::Error, in the normal build too.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>

#include "tsubu/io/importer.hpp"

namespace tsubu {
namespace {

TEST(FuzzRegressions, EverySavedCrasherIsHandled) {
  const std::filesystem::path root =
      std::filesystem::path(TSUBU_TEST_DATA_DIR) / ".." / "fuzz" / "regressions";
  if (!std::filesystem::exists(root)) GTEST_SKIP() << "no " << root;
  std::size_t n = 0;
  for (const auto& dir : std::filesystem::directory_iterator(root)) {
    const FileFormat format = parse_file_format(dir.path().filename().string());
    for (const auto& f : std::filesystem::directory_iterator(dir.path())) {
      std::ifstream in(f.path(), std::ios::binary);
      const std::string bytes((std::istreambuf_iterator<char>(in)),
                              std::istreambuf_iterator<char>());
      ImportOptions o;
      o.format = format;
      if (format == FileFormat::Raw) o.raw.dims = {2, 2, 2};
      try {
        const ImportResult r = import_memory(f.path().string(), bytes.data(), bytes.size(), o);
        EXPECT_FALSE(validate(r.object).has_value()) << f.path();
      } catch (const Error& e) {
        EXPECT_FALSE(e.where().file.empty()) << e.what();
      }
      ++n;
    }
  }
  EXPECT_GT(n, 0u);
}

}  // namespace
}  // namespace tsubu
