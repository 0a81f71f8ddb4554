// A stage: one costly step of an experiment (the demos of one shard of tuples, the merge of a
// dataset's shards, a pose encoder's pretraining, a training run, a finetune, an evaluation) as a
// plain value: its kind with its inputs and parameters, its content key and its output file. A
// stage is written to a small spec file and read back, so that another process (`tessera stage
// SPEC`, a cluster job) runs it and writes the same bytes as running it here.
//
// Spec file (JSON): {"format": "tessera-stage-1", "kind": "demos" | "merge" | "pretrain" |
// "train" | "finetune" | "evaluate", "key": "...", "output": "path", "inputs": {... the kind's
// inputs ...}}. Paths are as the run that built the stage gave them: relative ones are relative to
// its working directory.
#pragma once
#include <filesystem>
#include <string>
#include <variant>

#include "tess/experiment/cache.hpp"
#include "tess/experiment/demos.hpp"
#include "tess/experiment/evaluation.hpp"
#include "tess/experiment/pose_pretraining.hpp"
#include "tess/experiment/training.hpp"

namespace tess::experiment {

struct Stage {
  // the kind, with its inputs and parameters
  std::variant<DemoShard, DemoMerge, PosePretraining, Training, Evaluation> inputs;
  std::string key;               // content key: the output is cached under it
  std::filesystem::path output;  // the file run() writes
  const char* kind() const;      // "demos", "merge", "pretrain", "train", "finetune", "evaluate"
};

// The stage of a demo shard, keyed by its inputs, writing `output`.
Stage make_stage(DemoShard shard, std::filesystem::path output);
// The stage that merges a dataset's shards into the dataset file `output`, keyed by the dataset's
// key.
Stage make_stage(DemoMerge merge, std::filesystem::path output);
// The stage of a pose encoder's pretraining, keyed by describe(p), writing <cache>/encoder-KEY.tenc
// and its sidecar.
Stage make_stage(PosePretraining p, const StageContext& context);
// The stage of a training run, keyed by t.description, writing <cache>/policy-KEY.tpol
// (finetune-KEY.tpol) and its sidecar.
Stage make_stage(Training t, const StageContext& context);
// The stage of an evaluation, keyed by describe(e), writing <cache>/result-KEY.json, its videos
// going to <out>/videos/KEY.
Stage make_stage(Evaluation e, const StageContext& context);

// Runs the stage and writes its output file (atomically), whether or not it is there already.
void run(const Stage& stage, const StageContext& context);
// As run(), as the worker command does it: under the output's cache lock, and not at all when
// the output is made already (by another job of the same stage). False when it was made.
bool run_locked(const Stage& stage, const StageContext& context);
// True when the stage's output files are there (a training run's or a pretraining's: the
// checkpoint and its sidecar).
bool made(const Stage& stage);
// Reads the output back; throws std::runtime_error naming the file when it is truncated or is
// not what the stage writes.
void verify_output(const Stage& stage);

std::string to_spec(const Stage& stage);  // JSON text
// Throws std::runtime_error naming `path` when the text is not a stage spec.
Stage stage_from_spec(const std::string& text, const std::string& path);
void write_spec(const Stage& stage, const std::filesystem::path& path);  // atomically
Stage read_spec(const std::filesystem::path& path);

}  // namespace tess::experiment
