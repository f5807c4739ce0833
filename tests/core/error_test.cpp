#include "tsubu/core/error.hpp"

#include <gtest/gtest.h>

namespace tsubu {
namespace {

TEST(Error, MessageNamesFileLineByteAndKey) {
  const Error e(ErrorKind::Parse, "expected an integer",
                ErrorLocation{.file = "a.vtk", .line = 12, .byte_offset = 300, .key = "POINTS"});
  EXPECT_STREQ(e.what(), "a.vtk:12: byte 300: POINTS: expected an integer");
  EXPECT_EQ(e.kind(), ErrorKind::Parse);
  EXPECT_EQ(e.message(), "expected an integer");
  EXPECT_EQ(*e.where().line, 12u);
}

TEST(Error, PlainMessage) {
  const Error e = invalid_argument("passes must be at least 1");
  EXPECT_STREQ(e.what(), "passes must be at least 1");
  EXPECT_EQ(to_string(e.kind()), "invalid argument");
}

}  // namespace
}  // namespace tsubu
