// Results: each policy's failures are kept beside the pooled ones, and survive the JSON file.
#include "tess/experiment/result.hpp"

#include <gtest/gtest.h>

#include <nlohmann/json.hpp>

namespace {

using namespace tess::experiment;
using tess::sim::Failure;

// An evaluation of one tuple whose episodes ended as `ends` (Failure::none: a success).
EvalResult evaluation(const std::vector<Failure>& ends) {
  EvalResult e;
  e.tuples.resize(1);
  for (Failure f : ends) {
    Episode ep;
    ep.outcome.success = f == Failure::none;
    ep.outcome.failure = f;
    ep.outcome.reached = {ep.outcome.success ? std::optional<int>(10) : std::nullopt};
    e.episodes.push_back(ep);
    ++e.tuples[0].episodes;
    e.tuples[0].successes += ep.outcome.success;
  }
  return e;
}

ResultData two_policies() {
  ResultData r;
  r.task = "toy";
  r.stage_names = {"stage 1: pick"};
  r.tuples.push_back({{"cube"}, true, 0, 0, 0});
  r.runs.push_back(add_run(r, evaluation({Failure::none, Failure::none, Failure::timeout})));
  r.runs.push_back(add_run(r, evaluation({Failure::wrong_object, Failure::wrong_object})));
  finish(r);
  return r;
}

TEST(Result, KeepsEachPolicysFailures) {
  const ResultData r = two_policies();
  EXPECT_EQ(r.failures,
            (std::map<std::string, int>{{"none", 2}, {"timeout", 1}, {"wrong_object", 2}}));
  ASSERT_EQ(r.runs.size(), 2u);
  EXPECT_EQ(r.runs[0].failures, (std::map<std::string, int>{{"none", 2}, {"timeout", 1}}));
  EXPECT_EQ(r.runs[1].failures, (std::map<std::string, int>{{"wrong_object", 2}}));
}

TEST(Result, EachPolicysFailuresSurviveTheFile) {
  const ResultData r = two_policies();
  const ResultData back = result_from_json(to_json(r), "result.json");
  ASSERT_EQ(back.runs.size(), 2u);
  EXPECT_EQ(back.runs[0].failures, r.runs[0].failures);
  EXPECT_EQ(back.runs[1].failures, r.runs[1].failures);
  EXPECT_EQ(back.failures, r.failures);
}

TEST(Result, AnOlderResultLoadsWithoutThem) {
  nlohmann::json j = nlohmann::json::parse(to_json(two_policies()));
  for (auto& run : j.at("runs")) run.erase("failures");
  const ResultData back = result_from_json(j.dump(), "old.json");
  ASSERT_EQ(back.runs.size(), 2u);
  EXPECT_TRUE(back.runs[0].failures.empty());
  EXPECT_EQ(back.failures.at("wrong_object"), 2);
}

}  // namespace
