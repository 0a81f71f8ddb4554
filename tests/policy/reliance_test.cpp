// instruction_reliance: a policy whose demos differ only by their instruction must read it, and
// is far off when told another one; a policy whose instruction says nothing the observation does
// not is barely moved by it. The multiples are deterministic.
#include "tess/nn/reliance.hpp"

#include <gtest/gtest.h>

#include "synthetic.hpp"
#include "tess/nn/train.hpp"

namespace tess::nn {
namespace {

using test::small_config;
using test::smooth_demos;
using test::tiny_schedule;

TEST(Reliance, APolicyThatMustReadItsInstructionIsFarOffWhenToldAnother) {
  const PolicyConfig c = small_config(2, 4, {2});
  Dataset data = smooth_demos(c, 2, 24, 1);  // instructions 0 and 1
  data.demos[1].obs = data.demos[0].obs;     // the same observations: only the instruction tells
  data.demos[1].proprio = data.demos[0].proprio;
  const Policy p = train_policy(data, c, tiny_schedule(800));
  const std::vector<StageReliance> r = instruction_reliance(p, data);
  ASSERT_FALSE(r.empty());
  EXPECT_EQ(r[0].stage, 0);
  EXPECT_EQ(r[0].demos, 2);
  EXPECT_GT(r[0].windows, 16);  // the first steps of both demos (up to the next stage's start)
  ASSERT_EQ(r[0].other_level.size(), 1u);
  EXPECT_GT(r[0].other_tuple, 10.0) << "loss " << r[0].loss;
  EXPECT_DOUBLE_EQ(r[0].other_level[0], r[0].other_tuple);  // one slot: the other tuple
  const std::vector<StageReliance> again = instruction_reliance(p, data);
  EXPECT_EQ(again[0].loss, r[0].loss);
  EXPECT_EQ(again[0].other_tuple, r[0].other_tuple);
}

TEST(Reliance, ALargeSetIsMeasuredOnASampleOfItsTuplesAndWindows) {
  const PolicyConfig c = small_config(2, 4, {3});
  Dataset data = smooth_demos(c, 3, 24, 1);  // instructions 0, 1 and 2
  for (size_t d = 1; d < 3; ++d) {           // only the instruction tells them apart
    data.demos[d].obs = data.demos[0].obs;
    data.demos[d].proprio = data.demos[0].proprio;
  }
  const Policy p = train_policy(data, c, tiny_schedule(800));
  const std::vector<StageReliance> whole = instruction_reliance(p, data);
  const std::vector<StageReliance> sampled = instruction_reliance(p, data, 16, 7, {1, 12});
  ASSERT_FALSE(sampled.empty());
  EXPECT_GT(whole[0].windows, 12);
  EXPECT_EQ(sampled[0].windows, 12);
  EXPECT_GT(sampled[0].other_tuple, 10.0) << "loss " << sampled[0].loss;
  EXPECT_NE(sampled[0].other_tuple, whole[0].other_tuple);
  const std::vector<StageReliance> again = instruction_reliance(p, data, 16, 7, {1, 12});
  EXPECT_EQ(again[0].other_tuple, sampled[0].other_tuple);
  // Limits the set is within change nothing.
  const std::vector<StageReliance> within = instruction_reliance(p, data, 16, 7, {2, 100000});
  EXPECT_EQ(within[0].other_tuple, whole[0].other_tuple);
  EXPECT_EQ(within[0].loss, whole[0].loss);
}

TEST(Reliance, AnInstructionThatSaysNothingNewBarelyMovesThePolicy) {
  const PolicyConfig c = small_config(2, 4, {2});
  Dataset data = smooth_demos(c, 2, 24, 1);  // the observations tell the two demos apart
  for (int d = 0; d < 2; ++d) {              // and each comes with both instructions
    Demo copy = data.demos[static_cast<size_t>(d)];
    copy.instruction[0] = 1 - copy.instruction[0];
    data.demos.push_back(std::move(copy));
  }
  const Policy p = train_policy(data, c, tiny_schedule(800));
  const std::vector<StageReliance> r = instruction_reliance(p, data);
  ASSERT_FALSE(r.empty());
  EXPECT_LT(r[0].other_tuple, 1.1) << "loss " << r[0].loss;
}

}  // namespace
}  // namespace tess::nn
