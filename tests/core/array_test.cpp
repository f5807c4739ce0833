#include "tsubu/core/array.hpp"

#include <cmath>
#include <limits>

#include <gtest/gtest.h>

namespace tsubu {
namespace {

TEST(Array, CopyIsShallowCloneIsDeep) {
  Array<float> a{1.0f, 2.0f, 3.0f};
  Array<float> shallow = a;
  Array<float> deep = a.clone();
  a[1] = 20.0f;
  EXPECT_EQ(shallow[1], 20.0f);
  EXPECT_EQ(deep[1], 2.0f);
  EXPECT_TRUE(shallow.shares_with(a));
  EXPECT_FALSE(deep.shares_with(a));
}

TEST(Array, EmptyArrayGrowsThroughVector) {
  Array<int> a;
  EXPECT_TRUE(a.empty());
  a.vector().push_back(4);
  EXPECT_EQ(a.size(), 1u);
  EXPECT_EQ(a[0], 4);
}

TEST(ValueArray, TypesAndRange) {
  ValueArray u8 = Array<std::uint8_t>{3, 200, 7};
  EXPECT_EQ(u8.type(), DataType::U8);
  EXPECT_EQ(u8.finite_range(), (std::pair<double, double>{3.0, 200.0}));
  ValueArray f = Array<float>{1.0f, std::numeric_limits<float>::quiet_NaN(), -2.0f,
                              std::numeric_limits<float>::infinity()};
  EXPECT_EQ(f.type(), DataType::F32);
  EXPECT_EQ(f.finite_range(), (std::pair<double, double>{-2.0, 1.0}));
  EXPECT_EQ(f.non_finite_count(), 2u);
  ValueArray i16 = Array<std::int16_t>{-5, 5};
  EXPECT_EQ(i16.type(), DataType::I16);
  EXPECT_EQ(size_of(DataType::F64), 8u);
  EXPECT_EQ(to_string(DataType::U16), "u16");
}

TEST(ValueArray, CloneIsIndependent) {
  Array<double> d{1.0, 2.0};
  ValueArray v = d;
  ValueArray c = v.clone();
  d[0] = 9.0;
  EXPECT_EQ(v.at(0), 9.0);
  EXPECT_EQ(c.at(0), 1.0);
}

TEST(ValueArray, AllNaNHasEmptyRange) {
  ValueArray f = Array<float>{std::numeric_limits<float>::quiet_NaN()};
  EXPECT_EQ(f.finite_range(), (std::pair<double, double>{0.0, 0.0}));
}

}  // namespace
}  // namespace tsubu
