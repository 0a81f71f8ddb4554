// The machine's calls, chunks and imports, and the Interpreter facade around it.
#include "tess/lang/interpreter.hpp"

#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <iostream>
#include <optional>
#include <regex>
#include <sstream>

#include "machine.hpp"
#include "parser.hpp"

namespace tess::lang {

namespace fs = std::filesystem;

std::atomic<bool> Interpreter::interrupt_requested{false};

namespace {

constexpr size_t kTracebackKeep = 5;

// A script's text; the error says why it cannot be had (a folder, or the system's reason).
std::string read_file(const std::string& path) {
  std::error_code ec;
  if (fs::is_directory(path, ec)) throw Error("cannot open '" + path + "': it is a directory");
  errno = 0;
  std::ifstream in(path, std::ios::binary);
  if (!in)
    throw Error("cannot open '" + path + "': " + (errno ? std::strerror(errno) : "cannot read it"));
  std::ostringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

// Where errors about the command line's own files are reported: `tessera: error: ...`.
const Source& command_line() {
  static const Source source("tessera", "");
  return source;
}

// Restores the caller's frame when a call returns or throws.
struct FrameGuard {
  FrameGuard(Machine& m, Value* base)
      : m(m), base(base), fp(m.fp), closure(m.closure), module(m.module) {}
  ~FrameGuard() {
    while (m.sp > base) *--m.sp = Value();
    m.fp = fp;
    m.closure = closure;
    m.module = module;
    m.frames.pop_back();
  }
  Machine& m;
  Value* base;
  Value* fp;
  FunctionObj* closure;
  Module* module;
};

void drop_arguments(Machine& m, Value* base) {
  while (m.sp > base) *--m.sp = Value();
}

// A script function's name in error messages.
std::string display_name(const FunctionObj& f) {
  return f.name.empty() ? std::string("function") : f.name;
}

// Moves the arguments at base..sp into a CallArgs, checks the keywords against the builtin's
// and runs it. Its errors are reported at the call, outside the builtin.
Value call_builtin(Machine& m, FunctionObj& f, Value* base,
                   std::vector<std::pair<std::string, Value>>& keywords, SourcePos pos) {
  std::vector<Value> args(std::make_move_iterator(base), std::make_move_iterator(m.sp));
  drop_arguments(m, base);
  if (!keywords.empty()) {
    std::vector<std::string> accepted = f.builtin->keywords();
    for (auto& [name, value] : keywords)
      if (std::find(accepted.begin(), accepted.end(), name) == accepted.end())
        m.fail(pos, "unknown keyword argument '" + name + "' for " + f.name + "()" +
                        suggest(name, accepted) + "; it takes " + f.builtin->signature);
  }
  CallArgs call_args(f.name, std::move(args), std::move(keywords));
  std::string message;
  std::optional<SourcePos> at;  // of the call that made a stage which failed
  {
    // The builtin's frame shows in tracebacks of script functions it calls (map, sort...).
    m.frames.push_back(Machine::Frame{&f.name, pos});
    struct Pop {
      std::vector<Machine::Frame>& frames;
      ~Pop() { frames.pop_back(); }
    } pop{m.frames};
    try {
      if (!f.builtin->takes_deferred) {
        for (Value& v : call_args.positional()) v = settle(v);
        for (auto& kv : call_args.keywords()) kv.second = settle(kv.second);
      }
      return f.builtin->fn(m.in, call_args);
    } catch (const ErrorAt& e) {
      message = e.what();
      at = e.pos;
    } catch (const Error& e) {
      message = e.what();
    }
  }
  if (at) throw ScriptError(Diagnostic{*at, message, {}});
  m.fail(pos, message);
}

// Fails, dropping the arguments, when one more call would exceed the call depth or the slots.
void check_room_for_frame(Machine& m, const FunctionObj& f, Value* base, SourcePos pos) {
  if (m.frames.size() >= static_cast<size_t>(m.in.options().max_call_depth)) {
    drop_arguments(m, base);
    m.fail(pos, "stack overflow: more than " + std::to_string(m.in.options().max_call_depth) +
                    " nested calls (is a recursion missing its base case?)");
  }
  if (base + f.decl->slots + 1 >= m.stack.get() + m.capacity) {
    drop_arguments(m, base);
    m.fail(pos, "stack overflow: out of local slots");
  }
}

// Puts the keyword arguments into their parameters' slots; the n positional ones are at base
// already. Returns which parameters were given (empty when all were, by position); fails,
// dropping the arguments, on too many, unknown, repeated or missing ones.
std::vector<bool> bind_arguments(Machine& m, const FunctionObj& f, Value* base, size_t n,
                                 std::vector<std::pair<std::string, Value>>& keywords,
                                 SourcePos pos) {
  const FunctionDecl* d = f.decl;
  size_t params = d->params.size();
  if (n > params) {
    drop_arguments(m, base);
    m.fail(pos, display_name(f) + "() takes " + std::to_string(params) + " argument" +
                    (params == 1 ? "" : "s") + " but " + std::to_string(n) + " were given");
  }
  std::vector<bool> given;
  if (!keywords.empty() || n < params) {
    given.assign(params, false);
    for (size_t i = 0; i < n; ++i) given[i] = true;
    for (auto& [kw, value] : keywords) {
      size_t i = 0;
      while (i < params && d->params[i]->name != kw) ++i;
      if (i == params) {
        std::vector<std::string> names;
        for (const Decl* p : d->params) names.push_back(p->name);
        drop_arguments(m, base);
        m.fail(pos, display_name(f) + "() has no parameter '" + kw + "'" + suggest(kw, names));
      }
      if (given[i]) {
        drop_arguments(m, base);
        m.fail(pos, display_name(f) + "() got two values for '" + kw + "'");
      }
      base[i] = std::move(value);
      given[i] = true;
    }
    for (size_t i = 0; i < params; ++i)
      if (!given[i] && !d->defaults[i]) {
        drop_arguments(m, base);
        m.fail(pos, display_name(f) + "() is missing argument '" + d->params[i]->name + "'");
      }
  }
  return given;
}

// Makes base the current frame: evaluates the defaults of parameters not given (in the callee's
// frame, so they see its module) and boxes the parameters that closures capture.
void set_up_frame(Machine& m, FunctionObj& f, Value* base, const std::vector<bool>& given) {
  const FunctionDecl* d = f.decl;
  size_t params = d->params.size();
  m.fp = base;
  m.closure = &f;
  m.module = f.module;
  if (!given.empty())
    for (size_t i = 0; i < params; ++i)
      if (!given[i]) m.fp[i] = d->defaults[i]->eval(m);
  for (size_t i = 0; i < params; ++i)
    if (d->params[i]->captured) m.fp[i] = Value(new CellObj(std::move(m.fp[i])));
}

// Runs f's body in a new frame at base; the caller's frame is restored however it ends.
Value run_function(Machine& m, FunctionObj& f, Value* base, const std::vector<bool>& given,
                   SourcePos pos) {
  m.frames.push_back(Machine::Frame{&f.name, pos});
  m.sp = base + f.decl->slots;
  FrameGuard guard(m, base);
  set_up_frame(m, f, base, given);
  m.poll(pos);
  Value result = f.decl->body->eval(m);
  if (m.control == Machine::Control::Return) {
    result = std::move(m.returned);
    m.returned = Value();
    m.control = Machine::Control::None;
  }
  return result;
}

}  // namespace

Machine::Machine(Interpreter& interpreter)
    : in(interpreter),
      stack(new Value[interpreter.options().stack_slots]),
      capacity(interpreter.options().stack_slots) {
  sp = fp = stack.get();
  step_limit = in.options().max_steps;
}

Machine::~Machine() {
  // Values first (acyclic garbage goes now); the Heap frees cycles afterwards.
  returned = Value();
  main_module.reset();
  modules.clear();
  stack.reset();
}

std::vector<StackEntry> Machine::traceback(SourcePos pos) const {
  std::vector<StackEntry> out;
  bool in_function = false;
  for (const Frame& f : frames) in_function = in_function || f.function;
  if (!in_function) return out;
  SourcePos where = pos;
  for (size_t i = frames.size(); i-- > 0;) {
    const Frame& f = frames[i];
    std::string name = !f.function ? "" : f.function->empty() ? "<lambda>" : *f.function;
    out.push_back(StackEntry{name, where});
    where = f.call_site;
  }
  if (out.size() > 2 * kTracebackKeep + 1) {
    size_t skipped = out.size() - 2 * kTracebackKeep;
    std::vector<StackEntry> shortened(out.begin(), out.begin() + kTracebackKeep);
    shortened.push_back(StackEntry{std::to_string(skipped), SourcePos{}, true});
    shortened.insert(shortened.end(), out.end() - kTracebackKeep, out.end());
    out = std::move(shortened);
  }
  return out;
}

void Machine::fail(SourcePos pos, const std::string& message) {
  throw ScriptError(Diagnostic{pos, message, traceback(pos)});
}

void Machine::fail(SourcePos pos, const Error& e) {
  if (const auto* at = dynamic_cast<const ErrorAt*>(&e))
    throw ScriptError(Diagnostic{at->pos, e.what(), {}});
  fail(pos, std::string(e.what()));
}

void Machine::interrupted(SourcePos pos) {
  Interpreter::interrupt_requested.store(false);
  fail(pos, "interrupted");
}

Value Machine::call(const Value& callee, size_t n,
                    std::vector<std::pair<std::string, Value>>& keywords, SourcePos pos) {
  Value* base = sp - n;
  if (callee.type() != Type::Function) {
    drop_arguments(*this, base);
    fail(pos, "cannot call " + type_name(callee) + " " + repr(callee));
  }
  auto* f = callee.as<FunctionObj>();
  if (f->builtin) return call_builtin(*this, *f, base, keywords, pos);
  check_room_for_frame(*this, *f, base, pos);
  std::vector<bool> given = bind_arguments(*this, *f, base, n, keywords, pos);
  return run_function(*this, *f, base, given, pos);
}

Value Machine::call(const Value& callee, std::vector<Value> args, SourcePos pos) {
  Value* base = sp;
  if (sp + args.size() + 1 >= stack.get() + capacity) fail(pos, "stack overflow");
  for (Value& a : args) *sp++ = std::move(a);
  std::vector<std::pair<std::string, Value>> none;
  try {
    return call(callee, args.size(), none, pos);
  } catch (...) {
    drop_arguments(*this, base);
    throw;
  }
}

void Machine::bind_builtins(Module& m) {
  for (auto& [name, builtin] : in.builtins_) {
    Global& g = m.globals[m.slot(name)];
    if (g.defined && !g.builtin) continue;
    auto* f = new FunctionObj();
    f->name = name;
    f->builtin = builtin;
    g.value = Value(f);
    g.defined = true;
    g.builtin = true;
    g.is_mutable = false;
  }
}

Program& Machine::parse(std::shared_ptr<Source> source, Module& m) {
  // Kept even when parsing fails: diagnostics point into its source.
  programs.push_back(std::make_unique<Program>());
  Program& program = *programs.back();
  program.source = std::move(source);
  parse_program(program, m,
                [this](const std::string& name) { return in.builtins_.count(name) > 0; });
  return program;
}

Value Machine::run(std::shared_ptr<Source> source, Module& m) {
  Program& program = parse(std::move(source), m);
  Value* base = sp;
  if (sp + program.main->slots + 1 >= stack.get() + capacity) {
    // Reported at the first local that does not fit (200,000 nested loops, say).
    int room = static_cast<int>(stack.get() + capacity - sp) - 1;
    SourcePos where = program.main->pos;
    for (const auto& d : program.decls)
      if (d->owner == program.main && !d->global && d->slot >= room) {
        where = d->pos;
        break;
      }
    fail(where,
         "stack overflow: more than " + std::to_string(room) + " local variables in one chunk");
  }
  frames.push_back(Frame{nullptr, SourcePos{}});
  sp = base + program.main->slots;
  FrameGuard guard(*this, base);
  fp = base;
  closure = nullptr;
  module = &m;
  Value result = program.main->body->eval(*this);
  control = Control::None;
  return result;
}

// Modules are .tess files found on the search path: the importing script's folder, then the
// TESS_PATH folders, then (for `import name`) the standard library.
Value Machine::import(const Import& node) {
  const std::vector<std::string>& extra = in.options().module_dirs;
  std::vector<std::string> candidates;
  if (node.is_path) {
    if (fs::path(node.name).extension() != ".tess")
      fail(node.pos, "cannot import '" + node.name + "': only .tess modules can be imported");
    if (fs::path(node.name).is_absolute())
      fail(node.pos, "cannot import '" + node.name +
                         "': a module path is relative to the importing "
                         "script's folder (or to a TESS_PATH folder), not absolute");
    candidates.push_back((fs::path(module->dir) / node.name).string());
    for (const std::string& dir : extra) candidates.push_back((fs::path(dir) / node.name).string());
  } else {
    candidates.push_back((fs::path(module->dir) / (node.name + ".tess")).string());
    for (const std::string& dir : extra)
      candidates.push_back((fs::path(dir) / (node.name + ".tess")).string());
    for (const std::string& dir : in.options().stdlib_dirs)
      candidates.push_back((fs::path(dir) / (node.name + ".tess")).string());
  }
  std::string path;
  for (const std::string& c : candidates)
    if (fs::is_regular_file(c)) {
      path = fs::canonical(c).string();
      break;
    }
  if (path.empty()) {
    bool tess_path = !extra.empty();
    fail(node.pos, node.is_path
                       ? "cannot find '" + node.name + "' next to the importing script" +
                             (tess_path ? " or in TESS_PATH" : "")
                       : "cannot find module '" + node.name + "' (looked for " + node.name +
                             ".tess next to the script" + (tess_path ? ", in TESS_PATH" : "") +
                             " and in the standard library)");
  }
  auto cached = modules.find(path);
  if (cached != modules.end()) {
    if (std::find(loading.begin(), loading.end(), path) != loading.end()) {
      std::string chain;
      for (const std::string& p : loading) chain += fs::path(p).filename().string() + " -> ";
      fail(node.pos, "import cycle: " + chain + fs::path(path).filename().string());
    }
    return cached->second->globals.empty() ? Value() : cached->second->globals[0].value;
  }
  std::string text;
  try {
    text = read_file(path);
  } catch (const Error& e) {
    fail(node.pos, e.what());
  }
  auto mod = std::make_unique<Module>();
  mod->path = path;
  mod->dir = fs::path(path).parent_path().string();
  Module& m = *mod;
  m.slot("");  // slot 0 holds the module's record once it has loaded
  modules.emplace(path, std::move(mod));
  bind_builtins(m);
  loading.push_back(path);
  std::error_code ec;
  std::string shown = fs::relative(path, ec).string();
  if (ec || shown.empty() || shown.rfind("..", 0) == 0) shown = fs::path(path).filename().string();
  try {
    run(std::make_shared<Source>(shown, text), m);
  } catch (...) {
    loading.pop_back();
    modules.erase(path);
    throw;
  }
  loading.pop_back();
  Value record = make_record();
  for (const Global& g : m.globals)
    if (g.declared && g.defined && !g.name.empty()) record.as<RecordObj>()->set(g.name, g.value);
  m.globals[0].value = record;
  return record;
}

Value SpaceDeclaration::eval(Machine& m) const {
  SpaceSpec spec;
  spec.name = name;
  spec.pos = pos;
  for (const FactorNode& f : factors) {
    SpaceSpec::Factor factor;
    factor.name = f.name;
    factor.pos = f.pos;
    if (!f.levels) {
      factor.levels = f.literal;
      factor.level_pos = f.literal_pos;
    } else {
      Value v = f.levels->eval(m);
      if (v.type() == Type::Range) {
        for (int64_t i = v.as<RangeObj>()->lo; i <= v.as<RangeObj>()->hi; ++i) {
          factor.levels.push_back(Value::integer(i));
          if (factor.levels.size() > 100000) m.fail(f.levels->pos, "too many levels");
        }
      } else if (v.type() == Type::List) {
        for (const Value& level : v.as<ListObj>()->items) {
          Type t = level.type();
          if (t != Type::String && t != Type::Int && t != Type::Float && t != Type::Bool)
            m.fail(f.levels->pos, "levels of factor '" + f.name +
                                      "' must be names or numbers, got " + type_name(level));
          factor.levels.push_back(level);
        }
      } else {
        m.fail(f.levels->pos,
               "levels of factor '" + f.name + "' must be a list, got " + type_name(v));
      }
      factor.level_pos.assign(factor.levels.size(), f.levels->pos);
    }
    spec.factors.push_back(std::move(factor));
  }
  spec.constraints = constraints;
  return m.make_space(spec, pos);
}

Value Machine::make_space(const SpaceSpec& spec, SourcePos pos) {
  if (!in.space_maker_) fail(pos, "space declarations need the tessera runtime");
  try {
    return in.space_maker_(in, spec);
  } catch (const Error& e) {
    fail(pos, e.what());
  }
}

// ---- CallArgs -------------------------------------------------------------------------------

CallArgs::CallArgs(std::string function, std::vector<Value> positional,
                   std::vector<std::pair<std::string, Value>> keywords)
    : function_(std::move(function)),
      positional_(std::move(positional)),
      keywords_(std::move(keywords)) {}

const Value* CallArgs::keyword(std::string_view name) const {
  for (const auto& [k, v] : keywords_)
    if (k == name) return &v;
  return nullptr;
}

const Value* CallArgs::find(size_t i, std::string_view name) const {
  if (i < positional_.size()) return &positional_[i];
  return keyword(name);
}

void CallArgs::expect_count(size_t min, size_t max) const {
  size_t n = positional_.size();
  if (n >= min && n <= max) return;
  std::string want = min == max        ? std::to_string(min)
                     : max == SIZE_MAX ? "at least " + std::to_string(min)
                                       : std::to_string(min) + " to " + std::to_string(max);
  throw Error(function_ + "() takes " + want + " positional argument" +
              (max == 1 && min == 1 ? "" : "s") + " but " + std::to_string(n) +
              (n == 1 ? " was" : " were") + " given");
}

void CallArgs::type_error(std::string_view name, const char* expected, const Value& got) const {
  // Domain values print as whole tables: their type says enough.
  std::string shown = got.type() == Type::Native || got.is_nil() ? type_name(got)
                                                                 : type_name(got) + " " + repr(got);
  throw Error(function_ + "(): '" + std::string(name) + "' must be " + expected + ", got " + shown);
}

const Value& CallArgs::get(size_t i, std::string_view name) const {
  const Value* v = find(i, name);
  if (!v) throw Error(function_ + "() is missing argument '" + std::string(name) + "'");
  return *v;
}

int64_t CallArgs::get_int(size_t i, std::string_view name) const {
  const Value& v = get(i, name);
  if (v.is_int()) return v.as_int();
  if (v.is_float() && v.as_float() == static_cast<double>(static_cast<int64_t>(v.as_float())))
    return static_cast<int64_t>(v.as_float());
  type_error(name, "an int", v);
}

int64_t CallArgs::get_int(size_t i, std::string_view name, int64_t fallback) const {
  const Value* v = find(i, name);
  return v && !v->is_nil() ? get_int(i, name) : fallback;
}

double CallArgs::get_number(size_t i, std::string_view name) const {
  const Value& v = get(i, name);
  if (!v.is_number()) type_error(name, "a number", v);
  return v.as_number();
}

double CallArgs::get_number(size_t i, std::string_view name, double fallback) const {
  const Value* v = find(i, name);
  return v && !v->is_nil() ? get_number(i, name) : fallback;
}

bool CallArgs::get_bool(size_t i, std::string_view name, bool fallback) const {
  const Value* v = find(i, name);
  if (!v || v->is_nil()) return fallback;
  if (!v->is_bool()) type_error(name, "a bool", *v);
  return v->as_bool();
}

const std::string& CallArgs::get_string(size_t i, std::string_view name) const {
  const Value& v = get(i, name);
  if (v.type() != Type::String) type_error(name, "a string", v);
  return v.as<StringObj>()->text;
}

std::string CallArgs::get_string(size_t i, std::string_view name,
                                 const std::string& fallback) const {
  const Value* v = find(i, name);
  return v && !v->is_nil() ? get_string(i, name) : fallback;
}

ListObj* CallArgs::get_list(size_t i, std::string_view name) const {
  const Value& v = get(i, name);
  if (v.type() != Type::List) type_error(name, "a list", v);
  return v.as<ListObj>();
}

const Value& CallArgs::get_function(size_t i, std::string_view name) const {
  const Value& v = get(i, name);
  if (v.type() != Type::Function) type_error(name, "a function", v);
  return v;
}

std::vector<std::string> Builtin::keywords() const {
  std::vector<std::string> out;
  static const std::regex keyword(R"(([A-Za-z_][A-Za-z0-9_]*)\s*:)");
  for (std::sregex_iterator it(signature.begin(), signature.end(), keyword), end; it != end; ++it)
    out.push_back((*it)[1]);
  return out;
}

// ---- Interpreter ----------------------------------------------------------------------------

Interpreter::Interpreter(Options options)
    : options_(std::move(options)),
      heap_(std::make_unique<Heap>()),
      machine_(std::make_unique<Machine>(*this)),
      out_(&std::cout) {
  define_core_builtins(*this);
}

Interpreter::~Interpreter() {
  machine_.reset();
  builtins_.clear();
  at_end_.clear();  // what they hold goes before the heap
  heap_.reset();
}

void Interpreter::define(Builtin b) {
  auto shared = std::make_shared<const Builtin>(std::move(b));
  builtins_[shared->name] = shared;
  if (machine_->main_module) machine_->bind_builtins(*machine_->main_module);
}

void Interpreter::define(const std::string& group, const std::string& signature, std::string doc,
                         NativeFn fn) {
  define(Builtin{signature.substr(0, signature.find('(')), signature, std::move(doc), std::move(fn),
                 group});
}

std::shared_ptr<const Builtin> Interpreter::find_builtin(const std::string& name) const {
  auto it = builtins_.find(name);
  return it == builtins_.end() ? nullptr : it->second;
}

std::vector<std::shared_ptr<const Builtin>> Interpreter::builtins() const {
  std::vector<std::shared_ptr<const Builtin>> out;
  for (auto& [name, b] : builtins_) out.push_back(b);
  std::stable_sort(out.begin(), out.end(),
                   [](const auto& a, const auto& b) { return a->group < b->group; });
  return out;
}

void Interpreter::set_space_maker(SpaceMaker maker) { space_maker_ = std::move(maker); }

namespace {

Module& main_module(Machine& m, const std::string& dir) {
  if (!m.main_module) {
    m.main_module = std::make_unique<Module>();
    m.main_module->dir = dir;
    m.bind_builtins(*m.main_module);
  }
  return *m.main_module;
}

}  // namespace

void Interpreter::run_file(const std::string& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const Error& e) {
    throw ScriptError(Diagnostic{SourcePos{&command_line(), 0, 0}, e.what(), {}});
  }
  std::string dir = fs::path(path).parent_path().string();
  Module& m = main_module(*machine_, dir.empty() ? "." : dir);
  m.dir = dir.empty() ? "." : dir;
  machine_->run(std::make_shared<Source>(path, std::move(text)), m);
  run_at_end();
}

Value Interpreter::run_text(const std::string& name, const std::string& text) {
  Value v = machine_->run(std::make_shared<Source>(name, text), main_module(*machine_, "."));
  run_at_end();
  return v;
}

void Interpreter::run_at_end() {
  try {
    for (const auto& f : at_end_) f();
  } catch (const ErrorAt& e) {
    throw ScriptError(Diagnostic{e.pos, e.what(), {}});
  } catch (const Error& e) {
    throw ScriptError(Diagnostic{SourcePos{&command_line(), 0, 0}, e.what(), {}});
  }
}

std::vector<Diagnostic> Interpreter::check_file(const std::string& path) {
  std::string text;
  try {
    text = read_file(path);
  } catch (const Error& e) {
    return {Diagnostic{SourcePos{&command_line(), 0, 0}, e.what(), {}}};
  }
  Module scratch;
  machine_->bind_builtins(scratch);
  try {
    machine_->parse(std::make_shared<Source>(path, std::move(text)), scratch);
  } catch (const ScriptError& e) {
    return e.diagnostics();
  }
  return {};
}

Value Interpreter::call(const Value& function, std::vector<Value> args) {
  return machine_->call(function, std::move(args), SourcePos{});
}

std::vector<std::string> Interpreter::global_names() const {
  std::vector<std::string> out;
  for (auto& [name, b] : builtins_) out.push_back(name);
  if (machine_->main_module)
    for (const Global& g : machine_->main_module->globals)
      if (g.defined && !g.builtin && !g.name.empty()) out.push_back(g.name);
  std::sort(out.begin(), out.end());
  out.erase(std::unique(out.begin(), out.end()), out.end());
  return out;
}

std::string Interpreter::type_of(const std::string& expression) {
  return type_name(run_text("<type>", expression));
}

std::ostream& Interpreter::out() { return *out_; }

SourcePos Interpreter::call_pos() const {
  for (auto f = machine_->frames.rbegin(); f != machine_->frames.rend(); ++f)
    if (f->call_site.source) return f->call_site;
  return {};
}

std::string Interpreter::call_site() const {
  for (auto f = machine_->frames.rbegin(); f != machine_->frames.rend(); ++f)
    if (f->call_site.source)
      return f->call_site.source->name + ":" + std::to_string(f->call_site.line) + ":" +
             std::to_string(f->call_site.col);
  return "";
}
void Interpreter::set_out(std::ostream* out) { out_ = out; }

}  // namespace tess::lang
