// `tessera plan FILE`: the stage graph of a script and what it would cost, with nothing costly
// run. The script runs with its stage calls (demos, train_policy, finetune, evaluate) recorded:
// a call whose stages are cached gives its value as usual; any other gives a planned value,
// whose fields are nil, and the calls that read it are planned from their arguments. Nothing the
// script prints is shown; at its end (or where it stopped) the plan is printed: each stage with
// its size and the stages it needs, the stages by kind with how many are cached, and the
// CPU-hours and the wall time on each --cores count.
//
// A stage's cost is its size times a rate in CPU-seconds per item of its kind: the rate measured
// for its call by `plan --calibrate` (<out>/calibration/rates.csv), else the mean of its kind
// there, else the mean of the made stages of its kind in <out>/stages.csv (a finetune or a frozen
// camera policy's training with none takes a state training step's; an end-to-end encoder
// training's step has no stand-in, see experiment::timed_kind). --calibrate runs the calls up to
// the second evaluation, and the first two of each stage builtin, for real and shrunk (one demo per
// tuple, at most 100 training and 100 encoder steps, one trial of two tuples), into
// <out>/calibration/.
#pragma once
#include <memory>

#include "tess/lang/interpreter.hpp"

namespace tess::runtime {

class StagePlan;
// The plan of this interpreter's script (options().executor "plan" or "calibrate"); it prints
// itself when it goes, if the script's end has not printed it.
std::shared_ptr<StagePlan> make_stage_plan(lang::Interpreter& in);
// A stage call of the script, recorded; `fn` is the builtin.
lang::Value plan_call(StagePlan& plan, lang::Interpreter& in, lang::CallArgs& args,
                      const lang::NativeFn& fn);
void print_plan(StagePlan& plan);
// Whether v is the value of a stage call the plan has not made (report() writes nothing for it).
bool is_planned(const lang::Value& v);

}  // namespace tess::runtime
