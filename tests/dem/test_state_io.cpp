// The checkpoint blob writer and reader (dem/state_io.hpp): values, vectors and strings come back in the
// order written, empty ones included (an empty vector's data() is null: reading one must not hand that
// to memcpy, which UBSan reports — the ASan+UBSan build of docs/testing.md runs this test), and a
// truncated blob is an error, not a read past its end.
#include <gtest/gtest.h>

#include <cstdint>
#include <stdexcept>
#include <string>
#include <vector>

#include "sift/dem/state_io.hpp"

namespace {

using sift::dem::StateReader;
using sift::dem::StateWriter;

struct Pair {
  std::uint32_t i, j;
  double overlap;
};

TEST(StateIo, EmptyAndFilledVectorsAndStringsRoundTrip) {
  StateWriter w;
  w.put<std::int32_t>(-3);
  w.put_vector(std::vector<Pair>{});
  w.put_vector(std::vector<Pair>{{1, 2, 0.5}, {3, 4, 0.25}});
  w.put_string("");
  w.put_string("layout");
  w.put_vector(std::vector<double>{});
  StateReader r(w.bytes());
  EXPECT_EQ(r.get<std::int32_t>(), -3);
  EXPECT_TRUE(r.get_vector<Pair>().empty());
  const auto pairs = r.get_vector<Pair>();
  ASSERT_EQ(pairs.size(), 2u);
  EXPECT_EQ(pairs[1].i, 3u);
  EXPECT_EQ(pairs[1].j, 4u);
  EXPECT_EQ(pairs[1].overlap, 0.25);
  EXPECT_EQ(r.get_string(), "");
  EXPECT_EQ(r.get_string(), "layout");
  EXPECT_TRUE(r.get_vector<double>().empty());
  EXPECT_TRUE(r.done());
}

TEST(StateIo, TruncatedBlobIsAnError) {
  StateWriter w;
  w.put_vector(std::vector<double>{1.0, 2.0});
  auto bytes = w.bytes();
  bytes.pop_back();
  StateReader r(bytes);
  EXPECT_THROW(r.get_vector<double>(), std::runtime_error);
}

}  // namespace
