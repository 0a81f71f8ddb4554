// Stages written to a spec file and read back are the same stage, and a stage run from its
// spec file by `tessera stage` in a fresh process writes the same output as run in place.
#include "tess/experiment/stage.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>

#include "agents.hpp"
#include "policies.hpp"
#include "tess/base/fnv1a.hpp"
#include "tess/experiment/tokens.hpp"
#include "tess/nn/checkpoint.hpp"
#include "tess/nn/observation.hpp"

namespace tess::experiment {
namespace {

namespace fs = std::filesystem;

const test::Space kPickPlace{{"cube", "cylinder"}, {"bin", "mug"}, {}};

class StageTest : public ::testing::Test {
 protected:
  void SetUp() override {
    const auto* info = ::testing::UnitTest::GetInstance()->current_test_info();
    dir_ = fs::temp_directory_path() /
           ("tess_stage_" + std::string(info->name()) + "_" + std::to_string(::getpid()));
    fs::remove_all(dir_);
    fs::create_directories(dir_);
    context_.out_dir = dir_ / "out";
  }
  void TearDown() override { fs::remove_all(dir_); }

  Evaluation oracle_evaluation() const {
    Evaluation e;
    e.spec.scene = kPickPlace.scene();
    e.spec.tuples = kPickPlace.tuples();
    e.spec.tuples[1].in_train = true;
    e.spec.trials = 2;
    e.spec.seed = 3;
    e.spec.horizon = 150;  // the oracle needs 55 to 75 steps
    e.spec.progress = false;
    e.base.task = "pp";
    e.base.factors = {"o", "c"};
    e.base.stage_names = {"stage 1: pick", "stage 2: place"};
    e.base.trials = 2;
    for (const EvalTuple& t : e.spec.tuples)
      e.base.tuples.push_back({t.levels, t.in_train, 1, 0, 0});
    return e;
  }

  DemoShard demo_shard() const {
    DemoShard s;
    s.task = "pp";
    s.factors = {"o", "c"};
    s.scene = kPickPlace.scene();
    s.episode.horizon = 200;
    for (const EvalTuple& t : kPickPlace.tuples())
      if (s.jobs.size() < 2) s.jobs.push_back({t.levels, t.levels, t.task, 17 + s.jobs.size()});
    s.info.env_args = "{\"env_name\": \"pp\"}";
    s.info.key = "0123456789abcdef";
    s.info.attributes["planner"] = planner::describe(s.settings);
    return s;
  }

  // A dataset of two planned demos with the attributes demos() gives its files (and, with
  // `render`, both cameras' frames).
  fs::path demos_file(bool render = false) {
    DemosFacts facts;
    facts.task = "pp";
    facts.scene = kPickPlace.scene();
    facts.episode.horizon = 200;
    facts.vocab = {kPickPlace.objects, kPickPlace.receptacles};
    DemoShard shard = demo_shard();
    shard.episode.render = render;
    for (const DemoJob& j : shard.jobs) facts.instructions[tuple_key(j.tuple)] = j.instruction;
    shard.info = dataset_info(facts, "fedcba9876543210");
    const fs::path path = dir_ / "demos.hdf5";
    run(make_stage(shard, path), context_);
    return path;
  }

  Training state_training(const fs::path& data) const {
    Training t;
    t.description = "{\"test\": \"state training\"}";
    t.data = data.string();
    t.config = nn::state_config(4, {2, 2});
    t.config.width = 32;
    t.config.heads = 2;
    t.config.qformer_layers = 1;
    t.config.head_layers = 1;
    t.config.relative_positions = true;
    t.options.steps = 4;
    t.options.batch = 4;
    t.options.warmup = 1;
    t.options.seed = 5;
    t.options.start_steps = 16;
    t.options.start_repeat = 2;
    return t;
  }

  // Runs `tessera stage SPEC` in a new process and returns its exit status.
  static int run_in_fresh_process(const fs::path& spec) {
    const pid_t pid = fork();
    if (pid == 0) {
      execl(TESSERA_EXE, TESSERA_EXE, "stage", spec.c_str(), static_cast<char*>(nullptr));
      _exit(127);
    }
    int status = 0;
    waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  // Runs `stage` here (unless it ran already), and from its spec file (its output moved to
  // another file) in a fresh process; returns both outputs.
  std::pair<fs::path, fs::path> run_both_ways(Stage stage, bool ran = false) {
    if (!ran) run(stage, context_);
    const fs::path here = stage.output;
    stage.output = dir_ / ("fresh-" + here.filename().string());
    write_spec(stage, dir_ / "stage.json");
    EXPECT_EQ(run_in_fresh_process(dir_ / "stage.json"), 0);
    return {here, stage.output};
  }

  static std::string bytes(const fs::path& path) {
    std::ifstream in(path, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }

  fs::path dir_;
  StageContext context_;
};

TEST_F(StageTest, AnEvaluationReadBackFromItsSpecIsTheSameStage) {
  const Stage stage = make_stage(oracle_evaluation(), context_);
  const Stage back = stage_from_spec(to_spec(stage), "stage.json");
  EXPECT_EQ(to_spec(back), to_spec(stage));
  EXPECT_EQ(back.key, stage.key);
  EXPECT_EQ(back.output, stage.output);
  EXPECT_STREQ(back.kind(), "evaluate");
  EXPECT_EQ(describe(std::get<Evaluation>(back.inputs)),
            describe(std::get<Evaluation>(stage.inputs)));
}

TEST_F(StageTest, ADemoShardReadBackFromItsSpecIsTheSameStage) {
  const Stage stage = make_stage(demo_shard(), dir_ / "shard-0.hdf5");
  const Stage back = stage_from_spec(to_spec(stage), "stage.json");
  EXPECT_EQ(to_spec(back), to_spec(stage));
  EXPECT_STREQ(back.kind(), "demos");
  const DemoShard& s = std::get<DemoShard>(back.inputs);
  ASSERT_EQ(s.jobs.size(), 2u);
  EXPECT_EQ(sim::describe(s.jobs[1].stages.at(1)),
            sim::describe(demo_shard().jobs[1].stages.at(1)));
  EXPECT_EQ(s.settings, demo_shard().settings);
}

TEST_F(StageTest, ABadSpecIsNamed) {
  EXPECT_THROW(stage_from_spec("{\"format\": \"tessera-stage-1\", \"kind\": \"bake\"}", "x.json"),
               std::runtime_error);
  try {
    stage_from_spec("[]", "x.json");
    FAIL();
  } catch (const std::runtime_error& e) {
    EXPECT_NE(std::string(e.what()).find("stage spec 'x.json'"), std::string::npos) << e.what();
  }
}

TEST_F(StageTest, TheKeyFollowsTheInputs) {
  Evaluation a = oracle_evaluation(), b = oracle_evaluation();
  b.spec.seed = 4;
  EXPECT_NE(make_stage(a, context_).key, make_stage(b, context_).key);
  b = oracle_evaluation();
  b.spec.batch = 3;  // how episodes are grouped changes no bit of the result
  EXPECT_EQ(make_stage(a, context_).key, make_stage(b, context_).key);
}

TEST_F(StageTest, AnOracleEvaluationFromItsSpecInAFreshProcessWritesTheSameBytes) {
  const auto [here, fresh] = run_both_ways(make_stage(oracle_evaluation(), context_));
  ASSERT_TRUE(fs::exists(fresh));
  EXPECT_EQ(bytes(fresh), bytes(here));
  EXPECT_NE(bytes(here).find("\"successes\""), std::string::npos);
}

TEST_F(StageTest, APolicyEvaluationFromItsSpecInAFreshProcessWritesTheSameBytes) {
  // In place the policy in memory is evaluated; the fresh process loads its checkpoint.
  auto policy = std::make_shared<const nn::Policy>(test::random_state_policy(4, {2, 2}, true, 9));
  const fs::path checkpoint = dir_ / "policy.tpol";
  nn::save_policy(*policy, checkpoint.string());
  Evaluation e = oracle_evaluation();
  e.spec.trials = 1;
  e.spec.horizon = 30;
  e.policies.push_back({checkpoint.string(), "k", policy});
  const auto [here, fresh] = run_both_ways(make_stage(e, context_));
  ASSERT_TRUE(fs::exists(fresh));
  EXPECT_EQ(bytes(fresh), bytes(here));
}

TEST_F(StageTest, ADemoShardFromItsSpecInAFreshProcessWritesTheSameDemos) {
  const auto [here, fresh] = run_both_ways(make_stage(demo_shard(), dir_ / "shard-0.hdf5"));
  ASSERT_TRUE(fs::exists(fresh));
  // HDF5 stamps objects with their creation time, so the files are compared by content.
  const data::Dataset a = data::Dataset::open(here.string()),
                      b = data::Dataset::open(fresh.string());
  ASSERT_EQ(a.size(), 2);
  ASSERT_EQ(b.size(), a.size());
  EXPECT_EQ(b.info().key, a.info().key);
  EXPECT_EQ(b.info().attributes, a.info().attributes);
  for (int i = 0; i < a.size(); ++i) {
    const data::DemoRecord x = a.read(i), y = b.read(i);
    EXPECT_EQ(y.tuple, x.tuple);
    EXPECT_EQ(y.seed, x.seed);
    EXPECT_EQ(y.actions, x.actions);
    EXPECT_EQ(y.states, x.states);
    EXPECT_EQ(y.object, x.object);
    EXPECT_EQ(y.robot0_eef_pos, x.robot0_eef_pos);
  }
}

TEST_F(StageTest, AMergeFromItsSpecInAFreshProcessWritesTheSameDataset) {
  // Two shards of one demo each, merged in order.
  DemoShard first = demo_shard(), second = demo_shard();
  first.jobs.resize(1);
  second.jobs.erase(second.jobs.begin());
  DemoMerge merge{{}, first.info};
  for (auto [i, shard] : {std::pair{0, first}, std::pair{1, second}}) {
    const fs::path file = dir_ / ("shard-" + std::to_string(i) + ".hdf5");
    run(make_stage(shard, file), context_);
    merge.shards.push_back(file.string());
  }
  const Stage stage = make_stage(merge, dir_ / "merged.hdf5");
  EXPECT_STREQ(stage.kind(), "merge");
  EXPECT_EQ(stage.key, first.info.key);
  EXPECT_EQ(to_spec(stage_from_spec(to_spec(stage), "stage.json")), to_spec(stage));
  const auto [here, fresh] = run_both_ways(stage);
  const data::Dataset a = data::Dataset::open(here.string()),
                      b = data::Dataset::open(fresh.string());
  ASSERT_EQ(a.size(), 2);
  ASSERT_EQ(b.size(), 2);
  EXPECT_EQ(b.info().attributes, a.info().attributes);
  for (int i = 0; i < 2; ++i) {
    EXPECT_EQ(b.read(i).actions, a.read(i).actions);
    EXPECT_EQ(a.read(i).seed, demo_shard().jobs[i].seed);
  }
  EXPECT_NO_THROW(verify_output(stage));
}

TEST_F(StageTest, ATrainingReadBackFromItsSpecIsTheSameStage) {
  Training t = state_training(dir_ / "demos.hdf5");
  t.options.freeze = {"obs."};
  t.options.time = nn::TimeSampling::Beta;
  const Stage stage = make_stage(t, context_);
  const Stage back = stage_from_spec(to_spec(stage), "stage.json");
  EXPECT_EQ(to_spec(back), to_spec(stage));
  EXPECT_STREQ(back.kind(), "train");
  EXPECT_EQ(std::get<Training>(back.inputs).config, t.config);
  EXPECT_EQ(stage.output.filename().string(), "policy-" + stage.key + ".tpol");
  t.finetune = true;
  t.base = "base.tpol";
  const Stage finetune = make_stage(t, context_);
  EXPECT_STREQ(stage_from_spec(to_spec(finetune), "stage.json").kind(), "finetune");
  EXPECT_EQ(finetune.output.filename().string(), "finetune-" + stage.key + ".tpol");
}

TEST_F(StageTest, TrainingAndFinetuningFromTheirSpecsInAFreshProcessWriteTheSameBytes) {
  // In place the dataset is open already and converted through this session's cache.
  const fs::path data = demos_file();
  TrainingDataCache converted;
  Training t = state_training(data);
  t.loaded_data = std::make_shared<const data::Dataset>(data::Dataset::open(data.string()));
  Stage stage = make_stage(t, context_);
  const TrainedPolicy trained = run_training(t, stage.key, stage.output, &converted);
  const auto [here, fresh] = run_both_ways(stage, true);
  EXPECT_EQ(bytes(fresh), bytes(here));
  EXPECT_EQ(bytes(fresh.string() + ".json"), bytes(here.string() + ".json"));
  EXPECT_FALSE(fs::exists(fresh.string() + ".partial"));
  EXPECT_EQ(load_trained_policy(fresh.string()).vocab, trained.vocab);

  Training f = state_training(data);
  f.finetune = true;
  f.description = "{\"test\": \"finetune\"}";
  f.base = here.string();
  f.options.steps = 2;
  f.loaded_base = std::make_shared<const TrainedPolicy>(trained);
  const auto [tuned_here, tuned_fresh] = run_both_ways(make_stage(f, context_));
  EXPECT_EQ(bytes(tuned_fresh), bytes(tuned_here));
  EXPECT_NE(bytes(tuned_here), bytes(here));
}

TEST_F(StageTest, APretrainingReadBackFromItsSpecKeepsItsGrasps) {
  PosePretraining p{"demos.hdf5", "fedcba9876543210", 84, 84, 4, 20, 3, 5};
  const Stage stage = make_stage(p, context_);
  EXPECT_EQ(to_spec(stage_from_spec(to_spec(stage), "stage.json")), to_spec(stage));
  p.grasps = 0;
  EXPECT_NE(make_stage(p, context_).key, stage.key);
}

// The grasp layouts' frames show what the wandering hand's never do: the hand at an object and
// the object lifted in the gripper. They come after the demos' frames, drawn from the encoder's
// seed, so the same call gives the same frames.
TEST_F(StageTest, GraspLayoutsShowTheHandAtAndHoldingAnObject) {
  const data::Dataset d = data::Dataset::open(demos_file(true).string());
  nn::PoseEncoderConfig cfg;
  cfg.height = cfg.width = kPickPlace.scene().camera.height;
  cfg.targets = 4 * nn::kPoseDim;
  const auto plain = supervision_frames(d, cfg, 0, 0, 1.0f);
  const auto grasps = supervision_frames(d, cfg, 0, 12, 1.0f);
  const Eigen::Index demo_frames = plain->supervision.targets.cols();
  const Eigen::Index added = grasps->supervision.targets.cols() - demo_frames;
  EXPECT_GE(added, 12);  // about 4 a grasp
  EXPECT_LE(added, 120);
  const double rest = plain->supervision.targets(2, 0);  // the first object on the table
  double highest = 0;
  for (Eigen::Index j = demo_frames; j < grasps->supervision.targets.cols(); ++j)
    for (int o = 0; o < 2; ++o)
      highest = std::max<double>(highest, grasps->supervision.targets(o * nn::kPoseDim + 2, j));
  EXPECT_GT(highest, rest + 0.03);  // lifted in the gripper
  const auto again = supervision_frames(d, cfg, 0, 12, 1.0f);
  EXPECT_EQ(again->pixels, grasps->pixels);
}

// Converting a camera dataset encodes its demos on the training's threads, each with its own
// copy of the encoder: the tokens are those of one encoder reading the demos one by one.
TEST_F(StageTest, FramesEncodedOnTwoThreadsGiveTheTokensOfOne) {
  const data::Dataset d = data::Dataset::open(demos_file(true).string());
  nn::PoseEncoderConfig cfg;
  cfg.height = cfg.width = kPickPlace.scene().camera.height;
  cfg.targets = 4 * nn::kPoseDim;
  cfg.seed = 3;
  const nn::PoseEncoder encoder(cfg);
  for (const bool keypoints : {false, true}) {
    TrainingDataCache one, two;
    const auto serial = one.get(d, "rgb", &encoder, keypoints, false, 1);
    const auto threaded = two.get(d, "rgb", &encoder, keypoints, false, 2);
    ASSERT_EQ(threaded->data.demos.size(), 2u);
    for (int i = 0; i < 2; ++i) {
      const data::DemoRecord r = d.read(i, true);
      const Eigen::MatrixXf expected = pose_tokens(
          encoder, r.agentview_image.data(), r.robot0_eye_in_hand_image.data(), r.steps, keypoints);
      const nn::Demo& a = serial->data.demos[static_cast<std::size_t>(i)];
      const nn::Demo& b = threaded->data.demos[static_cast<std::size_t>(i)];
      EXPECT_TRUE(a.obs == expected) << "demo " << i;
      EXPECT_TRUE(b.obs == expected) << "demo " << i << ", keypoints " << keypoints;
      EXPECT_TRUE(b.proprio == a.proprio);
      EXPECT_EQ(b.instruction, a.instruction);
    }
  }
}

}  // namespace
}  // namespace tess::experiment
