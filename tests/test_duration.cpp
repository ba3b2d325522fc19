// Progress lines' durations (core/duration.h): rounded before they are split, so a minute never
// shows 60 seconds (issue #16: "ETA 2 min 60 s").
#include <gtest/gtest.h>

#include <cmath>

#include "duration.h"

TEST(Duration, RoundedBeforeSplit) {
  EXPECT_EQ(dibble::format_duration(0.4), "0 s");
  EXPECT_EQ(dibble::format_duration(59.4), "59 s");
  EXPECT_EQ(dibble::format_duration(59.6), "1 min 00 s");
  EXPECT_EQ(dibble::format_duration(179.7), "3 min 00 s");
  EXPECT_EQ(dibble::format_duration(185.2), "3 min 05 s");
  EXPECT_EQ(dibble::format_duration(3599.6), "1 h 00 min");
  EXPECT_EQ(dibble::format_duration(7325), "2 h 02 min");
  EXPECT_EQ(dibble::format_duration(NAN), "?");  // no steps yet: no rate
  EXPECT_EQ(dibble::format_duration(-1), "?");
}
