#include <gtest/gtest.h>

#include <thread>

#include "sim/core/mailbox.hpp"

using namespace cabsim;

namespace {
struct Pair { long a = 0; long b = 0; };  // b == -a always; a torn read would break it
}

TEST(LatestMailbox, ReaderSeesOnlyWholeNewestValues) {
  LatestMailbox<Pair> box;
  Pair p;
  EXPECT_FALSE(box.take(p));
  box.publish({1, -1});
  box.publish({2, -2});
  ASSERT_TRUE(box.take(p));
  EXPECT_EQ(p.a, 2);
  EXPECT_FALSE(box.take(p)) << "no fresh value since the last take";

  constexpr long kCount = 200000;
  std::thread writer([&] {
    for (long i = 3; i < kCount; ++i) box.publish({i, -i});
  });
  long last = 2;
  while (last < kCount - 1) {
    if (box.take(p)) {
      ASSERT_EQ(p.b, -p.a);
      ASSERT_GT(p.a, last - 1);
      last = p.a;
    }
  }
  writer.join();
}
