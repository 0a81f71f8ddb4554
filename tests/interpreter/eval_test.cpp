// Evaluator and parser through the public Interpreter API: values, errors with positions,
// native calls back into scripts, recursion limits, interruption and the cycle-freeing heap.
#include <gtest/gtest.h>

#include <sstream>
#include <thread>

#include "tess/lang/interpreter.hpp"

namespace tess::lang {
namespace {

Value run(Interpreter& in, const std::string& code) { return in.run_text("test.tess", code); }

std::string error_of(const std::string& code, Options o = {}) {
  Interpreter in(o);
  std::ostringstream sink;
  in.set_out(&sink);
  try {
    run(in, code);
  } catch (const ScriptError& e) {
    return e.formatted();
  }
  return "";
}

TEST(Eval, ValuesOfExpressions) {
  Interpreter in;
  EXPECT_EQ(run(in, "1 + 2 * 3").as_int(), 7);
  EXPECT_DOUBLE_EQ(run(in, "7 / 2").as_float(), 3.5);
  EXPECT_EQ(str(run(in, "[1, \"a\", {b: nil}]")), "[1, \"a\", {b: nil}]");
  EXPECT_EQ(str(run(in, "\"${1 + 1}x\"")), "2x");
  EXPECT_TRUE(run(in, "if 2 > 1 { true } else { false }").as_bool());
}

TEST(Eval, GlobalsPersistAcrossChunks) {
  Interpreter in;
  run(in, "var total = 1\nfn bump(n) { total = total + n }");
  run(in, "bump(4)");
  EXPECT_EQ(run(in, "total").as_int(), 5);
}

TEST(Eval, NativeCallsScriptFunction) {
  Interpreter in;
  Value f = run(in, "x => x * 10");
  EXPECT_EQ(in.call(f, {Value::integer(4)}).as_int(), 40);
}

TEST(Eval, ClosuresCaptureFreshBindingsPerIteration) {
  Interpreter in;
  EXPECT_EQ(str(run(in, "let fs = []\nfor i in 1..3 { push(fs, () => i) }\nmap(fs, f => f())")),
            "[1, 2, 3]");
}

TEST(Eval, ErrorsCarryPositionCaretAndStack) {
  std::string e = error_of("fn f(x) {\n  x + \"s\"\n}\nf(1)");
  EXPECT_NE(e.find("test.tess:2:5: error: cannot apply '+' to int and string"), std::string::npos)
      << e;
  EXPECT_NE(e.find("    ^"), std::string::npos) << e;
  EXPECT_NE(e.find("test.tess:4:2: in main chunk"), std::string::npos) << e;
}

TEST(Eval, SyntaxErrorsAreAllReported) {
  std::string e = error_of("let a = )\nlet b = 1\nlet c = ]\n");
  EXPECT_NE(e.find("test.tess:1:9"), std::string::npos) << e;
  EXPECT_NE(e.find("test.tess:3:9"), std::string::npos) << e;
}

TEST(Eval, DeepRecursionIsAnErrorNotACrash) {
  Options o;
  o.max_call_depth = 500;
  EXPECT_NE(error_of("fn f(n) { f(n + 1) }\nf(0)", o).find("stack overflow"), std::string::npos);
}

TEST(Eval, DeepNestingIsASyntaxError) {
  std::string code = std::string(1000, '[') + std::string(1000, ']');
  EXPECT_NE(error_of(code).find("nested too deeply"), std::string::npos);
}

TEST(Eval, StepLimit) {
  Options o;
  o.max_steps = 1000;
  EXPECT_NE(error_of("while true { }", o).find("step limit exceeded"), std::string::npos);
}

TEST(Eval, InterruptStopsARunningLoop) {
  Interpreter in;
  std::thread stopper([] {
    std::this_thread::sleep_for(std::chrono::milliseconds(50));
    Interpreter::interrupt_requested = true;
  });
  std::string message;
  try {
    run(in, "var i = 0\nwhile true { i = i + 1 }");
  } catch (const ScriptError& e) {
    message = e.formatted();
  }
  stopper.join();
  EXPECT_NE(message.find("interrupted"), std::string::npos);
  EXPECT_FALSE(Interpreter::interrupt_requested.load());
  EXPECT_EQ(run(in, "1 + 1").as_int(), 2);  // the session goes on
}

TEST(Eval, HeapFreesCycles) {
  size_t before = Heap::objects_alive();
  {
    Interpreter in;
    run(in,
        "let xs = []\npush(xs, xs)\nfn make() { fn self_ref() { self_ref }\n self_ref }\nlet g = "
        "make()");
    EXPECT_GT(Heap::objects_alive(), before);
  }
  EXPECT_EQ(Heap::objects_alive(), before);
}

TEST(Eval, BuiltinKeywordsComeFromTheSignature) {
  Builtin b{"f", "f(a, seed: 0, cover: \"marginals\")", "", nullptr};
  EXPECT_EQ(b.keywords(), (std::vector<std::string>{"seed", "cover"}));
}

TEST(Eval, SuggestionsPreferCloseNames) {
  EXPECT_EQ(suggest("cnt", {"cont", "obj"}), " (did you mean 'cont'?)");
  EXPECT_EQ(suggest("cuont", {"count"}), " (did you mean 'count'?)");
  EXPECT_EQ(suggest("x", {"y"}), "");
  EXPECT_EQ(suggest("zzzz", {"cont"}), "");
}

}  // namespace
}  // namespace tess::lang
