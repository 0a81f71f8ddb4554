// The content hash: its values are on disk (cache keys, checkpoint checksums), so they are pinned.
#include "tess/base/fnv1a.hpp"

#include <gtest/gtest.h>

#include <string>

namespace tess::base {
namespace {

TEST(Fnv1a, KeepsTheValuesOnDisk) {
  Fnv1a h;
  EXPECT_EQ(h.value(), 1469598103934665603ull);
  EXPECT_EQ(h.hex(), "14650fb0739d0383");
  h.add(std::string("abc"));
  EXPECT_EQ(h.hex(), "e16801510db89efd");
}

TEST(Fnv1a, BytesAddedInTurnHashAsOneBlock) {
  const std::string text = "tessera-cache-2\nsome description";
  Fnv1a parts;
  parts.add(text.substr(0, 7));
  parts.add(text.data() + 7, text.size() - 7);
  EXPECT_EQ(parts.value(), fnv1a(text.data(), text.size()));
  EXPECT_NE(fnv1a("a", 1), fnv1a("b", 1));
}

}  // namespace
}  // namespace tess::base
