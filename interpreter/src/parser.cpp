// Recursive-descent parser, with precedence climbing over one table of binary operators. Names
// are resolved as they are parsed (locals to slots, captured variables to upvalues, the rest to
// module globals).
// After a syntax error the parser skips to the next statement and goes on, so one run reports
// several errors. The grammar is written out in docs/language.md.
#include "parser.hpp"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <map>
#include <optional>
#include <set>
#include <stdexcept>

#include "tess/lang/lexer.hpp"

namespace tess::lang {

namespace {

constexpr int kMaxErrors = 20;
constexpr int kMaxNesting = 200;

struct Abort {};  // unwinds to the statement loop after an error was recorded

// ---- binary operators -----------------------------------------------------------------------
// Every binary operator in one table, parsed by precedence climbing (binary_expression). Levels
// go from loosest (1) to tightest; the prefix 'not' sits at its own level between 'and' and the
// comparisons, and unary '-' binds tighter than every binary operator. Inside `require`, '=>'
// (implication) is an operator too, looser than all; elsewhere it belongs to lambdas.
enum class Assoc { Left, Right, None };  // None: `a < b < c` and `1..2..3` are syntax errors

struct BinaryOperator {
  Tok token;
  int level;
  Assoc assoc;
  std::optional<Op> op;  // none for 'and', 'or' and '=>', which make Logical / Implication nodes
};

constexpr int kImplicationLevel = 0;
constexpr int kLoosestLevel = 1;
constexpr int kNotLevel = 3;
constexpr int kComparisonLevel = 4;
constexpr int kTightestLevel = 9;

constexpr BinaryOperator kBinaryOperators[] = {
    {Tok::Arrow, kImplicationLevel, Assoc::Right, std::nullopt},  // only inside `require`
    {Tok::Or, 1, Assoc::Left, std::nullopt},
    {Tok::And, 2, Assoc::Left, std::nullopt},
    // level 3: the prefix 'not'
    {Tok::EqEq, kComparisonLevel, Assoc::None, Op::Eq},
    {Tok::NotEq, kComparisonLevel, Assoc::None, Op::Ne},
    {Tok::Less, kComparisonLevel, Assoc::None, Op::Lt},
    {Tok::LessEq, kComparisonLevel, Assoc::None, Op::Le},
    {Tok::Greater, kComparisonLevel, Assoc::None, Op::Gt},
    {Tok::GreaterEq, kComparisonLevel, Assoc::None, Op::Ge},
    {Tok::In, kComparisonLevel, Assoc::None, Op::In},
    {Tok::Not, kComparisonLevel, Assoc::None, Op::NotIn},  // 'not in'
    {Tok::Pipe, 5, Assoc::Left, Op::Union},
    {Tok::Amp, 6, Assoc::Left, Op::Intersect},
    {Tok::DotDot, 7, Assoc::None, Op::Range},
    {Tok::Plus, 8, Assoc::Left, Op::Add},
    {Tok::Minus, 8, Assoc::Left, Op::Sub},
    {Tok::Star, kTightestLevel, Assoc::Left, Op::Mul},
    {Tok::Slash, kTightestLevel, Assoc::Left, Op::Div},
    {Tok::SlashSlash, kTightestLevel, Assoc::Left, Op::FloorDiv},
    {Tok::Percent, kTightestLevel, Assoc::Left, Op::Mod},
};

// Nodes that only a `require` constraint's tree holds: it is analysed into a SpaceSpec::Cond as
// soon as it is parsed, and never evaluated.
[[noreturn]] Value never_evaluated() {
  throw std::logic_error("a constraint's tree is not evaluated");
}

// A bare word: a factor or a level of the space (the runtime tells which), not a variable.
struct ConstraintWord : Node {
  ConstraintWord(SourcePos p, std::string w) : Node(p), word(std::move(w)) {}
  Value eval(Machine&) const override { never_evaluated(); }
  std::string word;
};

struct Implication : Node {
  Implication(SourcePos p, NodePtr l, NodePtr r)
      : Node(p), left(std::move(l)), right(std::move(r)) {}
  Value eval(Machine&) const override { never_evaluated(); }
  NodePtr left, right;
};

// `(c)`: kept because a parenthesised condition may stand where a level may (`a == (b == c)`).
struct Parenthesised : Node {
  Parenthesised(SourcePos p, NodePtr e) : Node(p), inner(std::move(e)) {}
  Value eval(Machine&) const override { never_evaluated(); }
  NodePtr inner;
};

struct Scope {
  std::vector<Decl*> decls;
  bool global = false;  // the main chunk's top level: declarations become module globals
};

struct FunctionState {
  FunctionDecl* decl;
  FunctionState* enclosing;
  std::vector<Scope> scopes;
  int loop_depth = 0;
};

class Parser {
 public:
  Parser(Program& program, Module& module, const std::function<bool(const std::string&)>& builtin)
      : program_(program), module_(module), is_builtin_(builtin) {}

  void run() {
    tokens_ = lex(*program_.source);
    FunctionDecl* main = new_function("", position(tokens_[0]));
    main->is_script = true;
    program_.main = main;
    FunctionState state{main, nullptr, {}, 0};
    fn_ = &state;
    state.scopes.push_back(Scope{{}, true});
    auto block = std::make_unique<Block>(position(tokens_[0]));
    while (!check(Tok::End) && !too_many()) {
      if (match(Tok::Semicolon)) continue;
      if (check(Tok::RBrace)) {
        error_here("unexpected '}' (no block is open)");
        advance();
        continue;
      }
      statement_into(block->statements);
    }
    main->body = std::move(block);
    main->slots = slots_of(main);
    if (errors_.empty()) report_undefined();  // after a syntax error they would be noise
    if (!errors_.empty()) throw ScriptError(std::move(errors_));
  }

 private:
  // ---- tokens ---------------------------------------------------------------------------
  const Token& peek(int k = 0) const {
    size_t i = std::min(pos_ + k, tokens_.size() - 1);
    return tokens_[i];
  }
  bool check(Tok t) const { return peek().kind == t; }
  const Token& advance() {
    const Token& t = tokens_[pos_];
    if (pos_ + 1 < tokens_.size()) ++pos_;
    return t;
  }
  bool match(Tok t) {
    if (!check(t)) return false;
    advance();
    return true;
  }
  const Token& expect(Tok t, const std::string& context) {
    if (check(t)) return advance();
    error_here(std::string("expected ") + tok_name(t) + " " + context);
    throw Abort{};
  }
  SourcePos position(const Token& t) const {
    return SourcePos{program_.source.get(), t.line, t.col};
  }
  SourcePos here() const { return position(peek()); }

  static size_t token_end(const Token& t) {
    return t.offset + t.text.size() + (t.kind == Tok::String ? 2 : 0);
  }

  static std::string describe(const Token& t) {
    switch (t.kind) {
      case Tok::End:
        return "end of file";
      case Tok::String:
        return "string \"" + std::string(t.text) + "\"";
      case Tok::Error:
        return "'?'";
      default:
        return "'" + std::string(t.text) + "'";
    }
  }

  // ---- errors ---------------------------------------------------------------------------
  void error_at(const Token& t, const std::string& message) {
    if (t.kind == Tok::Error) {
      errors_.push_back(Diagnostic{position(t), std::string(t.text), {}});
      return;
    }
    errors_.push_back(Diagnostic{position(t), message + ", found " + describe(t), {}});
  }
  // "expected ..." messages name what was found instead.
  void error_here(const std::string& message) {
    if (message.rfind("expected", 0) == 0)
      error_at(peek(), message);
    else
      error_pos(here(), message);
  }
  void error_pos(SourcePos p, const std::string& message) {
    errors_.push_back(Diagnostic{p, message, {}});
  }
  bool too_many() {
    if (static_cast<int>(errors_.size()) < kMaxErrors) return false;
    if (!gave_up_) {
      gave_up_ = true;
      error_pos(here(), "too many errors; stopping here");
    }
    return true;
  }

  // Skip to something that can start a statement: a token on a new line once the brackets
  // the failed statement opened are closed, or the '}' that closes the enclosing block.
  void synchronize(size_t statement_start) {
    int open = 0;
    for (size_t i = statement_start; i < pos_; ++i) open += bracket(tokens_[i].kind);
    if (open < 0) open = 0;
    if (pos_ == statement_start && !check(Tok::End)) {
      open += bracket(peek().kind);
      advance();
    }
    while (!check(Tok::End)) {
      const Token& t = peek();
      int b = bracket(t.kind);
      if (t.newline_before && starts_statement(t.kind) && pos_ != statement_start) return;
      if (b < 0 && open == 0) {
        if (t.kind == Tok::RBrace) return;
      } else if (open == 0 && (t.newline_before || t.kind == Tok::Semicolon)) {
        match(Tok::Semicolon);
        return;
      }
      open = std::max(0, open + b);
      advance();
    }
  }

  static bool starts_statement(Tok k) {
    switch (k) {
      case Tok::Let:
      case Tok::Var:
      case Tok::Fn:
      case Tok::For:
      case Tok::While:
      case Tok::Return:
      case Tok::Import:
      case Tok::Space:
      case Tok::Require:
        return true;
      default:
        return false;
    }
  }

  // After '.', before ':' in arguments and records, keywords are plain names (T.space).
  bool name_like(int k = 0) const {
    Tok t = peek(k).kind;
    return t == Tok::Ident || (t >= Tok::Let && t <= Tok::Require);
  }

  static int bracket(Tok k) {
    if (k == Tok::LParen || k == Tok::LBracket || k == Tok::LBrace) return 1;
    if (k == Tok::RParen || k == Tok::RBracket || k == Tok::RBrace) return -1;
    return 0;
  }

  // ---- declarations and names -------------------------------------------------------------
  FunctionDecl* new_function(std::string name, SourcePos p) {
    program_.functions.push_back(std::make_unique<FunctionDecl>());
    FunctionDecl* f = program_.functions.back().get();
    f->name = std::move(name);
    f->pos = p;
    return f;
  }

  int slots_of(FunctionDecl* f) { return next_slot_[f]; }

  Decl* declare(const std::string& name, SourcePos p, bool is_mutable) {
    program_.decls.push_back(std::make_unique<Decl>());
    Decl* d = program_.decls.back().get();
    d->name = name;
    d->pos = p;
    d->is_mutable = is_mutable;
    d->owner = fn_->decl;
    Scope& scope = fn_->scopes.back();
    if (scope.global) {
      d->global = true;
      d->slot = module_.slot(name);
      module_.globals[d->slot].declared = true;
    } else {
      d->slot = next_slot_[fn_->decl]++;
    }
    scope.decls.push_back(d);
    return d;
  }

  static Decl* find_in(FunctionState* f, const std::string& name) {
    for (auto s = f->scopes.rbegin(); s != f->scopes.rend(); ++s)
      for (auto d = s->decls.rbegin(); d != s->decls.rend(); ++d)
        if ((*d)->name == name) return *d;
    return nullptr;
  }

  int add_capture(FunctionState* f, bool from_parent_local, int index, Decl* decl) {
    auto& caps = f->decl->captures;
    for (size_t i = 0; i < caps.size(); ++i)
      if (caps[i].decl == decl) return static_cast<int>(i);
    caps.push_back(Capture{from_parent_local, index, decl});
    return static_cast<int>(caps.size()) - 1;
  }

  // The capture index of `name` in f, or -1 when it is not a local of an enclosing function.
  int resolve_upvalue(FunctionState* f, const std::string& name, Decl** found) {
    if (!f->enclosing) return -1;
    if (Decl* d = find_in(f->enclosing, name)) {
      if (d->global) {
        *found = d;
        return -1;
      }
      d->captured = true;
      *found = d;
      return add_capture(f, true, d->slot, d);
    }
    int outer = resolve_upvalue(f->enclosing, name, found);
    if (outer < 0) return -1;
    return add_capture(f, false, outer, *found);
  }

  NodePtr reference(const std::string& name, SourcePos p) {
    if (Decl* d = find_in(fn_, name)) {
      if (d->global) return global_ref(name, p);
      return std::make_unique<LocalRef>(p, d);
    }
    Decl* found = nullptr;
    int up = resolve_upvalue(fn_, name, &found);
    if (up >= 0) return std::make_unique<UpvalueRef>(p, up, found);
    return global_ref(name, p);
  }

  NodePtr global_ref(const std::string& name, SourcePos p) {
    int slot = module_.slot(name);
    uses_.push_back({name, p});
    return std::make_unique<GlobalRef>(p, slot, name);
  }

  // Names used as globals that nothing declares: reported before the chunk runs.
  // A suggestion comes from the script's own names when one is close, else from the builtins.
  void report_undefined() {
    std::vector<std::string> known, builtins;
    for (const Global& g : module_.globals)
      if (g.declared || g.defined) (g.builtin && !g.declared ? builtins : known).push_back(g.name);
    std::set<std::string> reported;
    for (auto& [name, p] : uses_) {
      int slot = module_.slot(name);
      const Global& g = module_.globals[slot];
      if (g.declared || g.defined || is_builtin_(name) || reported.count(name)) continue;
      reported.insert(name);
      std::vector<std::string> candidates = known;
      for (const auto& scope_name : local_names_seen_) candidates.push_back(scope_name);
      std::string hint = suggest(name, candidates);
      if (hint.empty()) hint = suggest(name, builtins);
      error_pos(p, "undefined name '" + name + "'" + hint);
    }
  }

  // ---- statements -----------------------------------------------------------------------
  void statement_into(std::vector<NodePtr>& out) {
    size_t start = pos_;
    try {
      NodePtr s = statement();
      end_statement();
      if (s) out.push_back(std::move(s));
    } catch (const Abort&) {
      synchronize(start);
    }
  }

  void end_statement() {
    if (match(Tok::Semicolon)) return;
    if (check(Tok::RBrace) || check(Tok::End) || peek().newline_before) return;
    error_here("expected a new line or ';' after the statement");
    throw Abort{};
  }

  // statement := let | var | fn NAME | for | while | break | continue | return | import
  //            | space | expression ['=' expression]
  NodePtr statement() {
    switch (peek().kind) {
      case Tok::Let:
      case Tok::Var:
        return let_statement();
      case Tok::Fn:
        if (peek(1).kind == Tok::Ident) return fn_statement();
        break;
      case Tok::For:
        return for_statement();
      case Tok::While:
        return while_statement();
      case Tok::Break:
      case Tok::Continue:
        return jump_statement();
      case Tok::Return:
        return return_statement();
      case Tok::Import:
        return import_statement();
      case Tok::Space:
        return space_statement();
      case Tok::Require:
        error_here("'require' belongs inside a space block");
        throw Abort{};
      default:
        break;
    }
    NodePtr e = expression();
    if (check(Tok::Eq)) return assignment(std::move(e));
    return e;
  }

  // let_statement := ('let' | 'var') NAME '=' expression
  NodePtr let_statement() {
    bool is_mutable = advance().kind == Tok::Var;
    const Token& name = expect(Tok::Ident, is_mutable ? "after 'var'" : "after 'let'");
    auto node = std::make_unique<Let>(position(name));
    expect(Tok::Eq, "after the name in a declaration");
    node->value = expression();
    // Declared after the value, so `let x = x + 1` reads the outer x.
    node->decl = declare(std::string(name.text), position(name), is_mutable);
    note_local(node->decl);
    return node;
  }

  // fn_statement := 'fn' NAME '(' params ')' block
  NodePtr fn_statement() {
    advance();
    const Token& name = advance();
    auto node = std::make_unique<Let>(position(name));
    // Declared before the body so that the function can call itself.
    node->decl = declare(std::string(name.text), position(name), false);
    note_local(node->decl);
    node->value = function_rest(std::string(name.text), position(name), true);
    return node;
  }

  // for_statement := 'for' NAME 'in' expression block
  NodePtr for_statement() {
    auto node = std::make_unique<For>(position(advance()));
    const Token& name = expect(Tok::Ident, "after 'for'");
    expect(Tok::In, "after the loop variable");
    node->iterable = expression_no_record();
    push_scope();
    node->variable = declare(std::string(name.text), position(name), false);
    ++fn_->loop_depth;
    node->body = block("for the loop body");
    --fn_->loop_depth;
    pop_scope();
    return node;
  }

  // while_statement := 'while' expression block
  NodePtr while_statement() {
    auto node = std::make_unique<While>(position(advance()));
    node->condition = expression_no_record();
    ++fn_->loop_depth;
    node->body = block("for the loop body");
    --fn_->loop_depth;
    return node;
  }

  NodePtr jump_statement() {
    const Token& t = advance();
    bool is_break = t.kind == Tok::Break;
    if (fn_->loop_depth == 0) {
      error_pos(position(t),
                std::string("'") + (is_break ? "break" : "continue") + "' outside a loop");
      throw Abort{};
    }
    return std::make_unique<Jump>(position(t), is_break);
  }

  // return_statement := 'return' [expression]
  NodePtr return_statement() {
    const Token& t = advance();
    if (fn_->decl->is_script) {
      error_pos(position(t), "'return' outside a function");
      throw Abort{};
    }
    auto node = std::make_unique<Return>(position(t));
    if (!check(Tok::RBrace) && !check(Tok::End) && !check(Tok::Semicolon) && !peek().newline_before)
      node->value = expression();
    return node;
  }

  // import_statement := 'import' (NAME | STRING) ['as' NAME]
  NodePtr import_statement() {
    const Token& kw = advance();
    auto import = std::make_unique<Import>(position(kw));
    std::string binding;
    if (check(Tok::Ident)) {
      import->name = std::string(advance().text);
      binding = import->name;
    } else if (check(Tok::String)) {
      import->name = std::string(advance().text);
      import->is_path = true;
      std::string base = import->name.substr(import->name.find_last_of('/') + 1);
      if (base.size() > 5 && base.substr(base.size() - 5) == ".tess") base.resize(base.size() - 5);
      binding = base;
    } else {
      error_here("expected a module name or a quoted path after 'import'");
      throw Abort{};
    }
    SourcePos bind_pos = position(kw);
    if (match(Tok::As)) {
      const Token& alias = expect(Tok::Ident, "after 'as'");
      binding = std::string(alias.text);
      bind_pos = position(alias);
    }
    auto node = std::make_unique<Let>(position(kw));
    node->value = std::move(import);
    node->decl = declare(binding, bind_pos, false);
    return node;
  }

  NodePtr assignment(NodePtr target) {
    const Token& eq = advance();
    SourcePos p = position(eq);
    NodePtr value = expression();
    if (auto* idx = dynamic_cast<Index*>(target.get())) {
      auto node = std::make_unique<SetIndex>(target->pos);
      node->object = std::move(idx->object);
      node->key = std::move(idx->key);
      node->value = std::move(value);
      return node;
    }
    if (auto* field = dynamic_cast<Field*>(target.get())) {
      auto node = std::make_unique<SetField>(target->pos);
      node->object = std::move(field->object);
      node->name = field->name;
      node->value = std::move(value);
      return node;
    }
    Decl* decl = nullptr;
    if (auto* l = dynamic_cast<LocalRef*>(target.get()))
      decl = l->decl;
    else if (auto* u = dynamic_cast<UpvalueRef*>(target.get()))
      decl = u->decl;
    else if (auto* g = dynamic_cast<GlobalRef*>(target.get())) {
      Decl* d = find_in(fn_, g->name);
      if (!d && fn_->enclosing) {
        for (FunctionState* f = fn_->enclosing; f && !d; f = f->enclosing) d = find_in(f, g->name);
      }
      decl = d;  // globals of earlier chunks are checked when the assignment runs
    } else {
      error_pos(p, "cannot assign to this expression (only names, x[i] and x.field)");
      throw Abort{};
    }
    if (decl && !decl->is_mutable) {
      error_pos(target->pos, "cannot assign to '" + decl->name +
                                 "': it was declared with 'let' (use 'var' to make it mutable)");
      throw Abort{};
    }
    return std::make_unique<Assign>(p, std::move(target), std::move(value));
  }

  // block := '{' statement* '}'
  NodePtr block(const char* what) {
    if (!check(Tok::LBrace)) {
      error_here(std::string("expected '{' ") + what);
      throw Abort{};
    }
    auto node = std::make_unique<Block>(position(advance()));
    push_scope();
    while (!check(Tok::RBrace) && !check(Tok::End) && !too_many()) {
      if (match(Tok::Semicolon)) continue;
      statement_into(node->statements);
    }
    pop_scope();
    if (!check(Tok::RBrace)) {
      error_here("expected '}' to close the block opened at line " +
                 std::to_string(node->pos.line));
      throw Abort{};
    }
    advance();
    return node;
  }

  void push_scope() { fn_->scopes.push_back(Scope{}); }
  void pop_scope() { fn_->scopes.pop_back(); }
  void note_local(Decl* d) { local_names_seen_.push_back(d->name); }

  // ---- functions ------------------------------------------------------------------------
  // function_rest := '(' [param {',' param}] ')' block ;  param := NAME [':' expression]
  NodePtr function_rest(std::string name, SourcePos p, bool named) {
    FunctionDecl* f = new_function(std::move(name), p);
    FunctionState state{f, fn_, {Scope{}}, 0};
    f->parent = fn_->decl;
    FunctionState* saved = fn_;
    fn_ = &state;
    try {
      expect(Tok::LParen, named ? "after the function name" : "after 'fn'");
      parameters(f, Tok::RParen);
      f->body = block("for the function body");
    } catch (...) {
      fn_ = saved;
      throw;
    }
    f->slots = slots_of(f);
    fn_ = saved;
    return std::make_unique<Lambda>(p, f);
  }

  void parameters(FunctionDecl* f, Tok close) {
    std::set<std::string> seen;
    if (!check(close)) {
      do {
        const Token& pname = expect(Tok::Ident, "for a parameter");
        std::string n(pname.text);
        if (!seen.insert(n).second) {
          error_pos(position(pname), "duplicate parameter '" + n + "'");
          throw Abort{};
        }
        NodePtr def;
        if (match(Tok::Colon))
          def = expression();
        else if (!f->defaults.empty() && f->defaults.back()) {
          error_pos(position(pname),
                    "parameter '" + n + "' without a default follows one with a default");
          throw Abort{};
        }
        f->params.push_back(declare(n, position(pname), false));
        f->defaults.push_back(std::move(def));
      } while (match(Tok::Comma));
    }
    expect(close, "after the parameters");
  }

  // lambda := NAME '=>' body | '(' params ')' '=>' body ; body := block | expression
  NodePtr lambda() {
    SourcePos p = here();
    FunctionDecl* f = new_function("", p);
    FunctionState state{f, fn_, {Scope{}}, 0};
    f->parent = fn_->decl;
    FunctionState* saved = fn_;
    fn_ = &state;
    try {
      if (check(Tok::Ident)) {
        const Token& pname = advance();
        f->params.push_back(declare(std::string(pname.text), position(pname), false));
        f->defaults.push_back(nullptr);
      } else {
        advance();  // '('
        parameters(f, Tok::RParen);
      }
      expect(Tok::Arrow, "in the lambda");
      if (check(Tok::LBrace) && !record_ahead())
        f->body = block("for the lambda body");
      else
        f->body = expression();
    } catch (...) {
      fn_ = saved;
      throw;
    }
    f->slots = slots_of(f);
    fn_ = saved;
    return std::make_unique<Lambda>(p, f);
  }

  bool lambda_ahead() const {
    if (peek().kind == Tok::Ident) return peek(1).kind == Tok::Arrow;
    if (peek().kind != Tok::LParen) return false;
    int depth = 0;
    for (size_t i = pos_; i < tokens_.size(); ++i) {
      Tok k = tokens_[i].kind;
      if (k == Tok::LParen)
        ++depth;
      else if (k == Tok::RParen && --depth == 0)
        return i + 1 < tokens_.size() && tokens_[i + 1].kind == Tok::Arrow;
      else if (k == Tok::End)
        return false;
    }
    return false;
  }

  // '{' starts a record when it is '{}' or '{ name :' / '{ "key" :'.
  bool record_ahead() const {
    if (peek().kind != Tok::LBrace) return false;
    Tok a = peek(1).kind, b = peek(2).kind;
    return a == Tok::RBrace || ((name_like(1) || a == Tok::String) && b == Tok::Colon);
  }

  // ---- expressions ----------------------------------------------------------------------
  struct Nest {
    explicit Nest(Parser& p) : parser(p) {
      if (++parser.nesting_ > kMaxNesting) {
        --parser.nesting_;
        parser.error_here("expression nested too deeply");
        throw Abort{};
      }
    }
    ~Nest() { --parser.nesting_; }
    Parser& parser;
  };

  // expression := lambda | binary(kLoosestLevel) ; in a constraint, binary(kImplicationLevel)
  NodePtr expression() {
    Nest nest(*this);
    if (in_constraint_) return binary_expression(kImplicationLevel);
    if (lambda_ahead()) return lambda();
    return binary_expression(kLoosestLevel);
  }

  // Conditions of for/while are followed by a block, never a record.
  NodePtr expression_no_record() { return expression_with(no_record_, true); }

  // An expression parsed with `flag` set to `value`; the flag is restored, also after an error.
  NodePtr expression_with(bool& flag, bool value) {
    bool saved = flag;
    flag = value;
    NodePtr e;
    try {
      e = expression();
    } catch (...) {
      flag = saved;
      throw;
    }
    flag = saved;
    return e;
  }

  // binary(L) := prefix {OP binary(level(OP) + 1)}, for the operators OP of kBinaryOperators
  // whose level is L or tighter; prefix := 'not' binary(kNotLevel) (only when L allows it) | unary
  NodePtr binary_expression(int min_level) {
    NodePtr left = min_level <= kNotLevel && prefix_not_here() ? not_expression() : unary();
    int max_level = kTightestLevel;
    while (const BinaryOperator* op = binary_operator_here()) {
      if (op->level < min_level || op->level > max_level) break;
      SourcePos p = position(advance());
      if (op->token == Tok::Not) advance();  // 'not in'
      left = combine(*op, p, std::move(left), right_operand(*op));
      // In a constraint a second comparison is left for the statement's end to reject.
      if (op->level == kComparisonLevel && !in_constraint_) reject_chained_comparison();
      // The right operand took every tighter operator, so what follows is of this level or
      // looser; after a non-associative one (`1..2`), strictly looser: a second '..' is left
      // for the statement's end to reject.
      max_level = op->assoc == Assoc::None ? op->level - 1 : op->level;
    }
    return left;
  }

  // The binary operator at the current token: 'not' only as 'not in', and '-' not at the start
  // of a line (there it begins a new statement).
  const BinaryOperator* binary_operator_here() const {
    const Token& t = peek();
    if (t.kind == Tok::Not && peek(1).kind != Tok::In) return nullptr;
    if (t.kind == Tok::Minus && t.newline_before) return nullptr;
    if (t.kind == Tok::Arrow && !in_constraint_) return nullptr;
    for (const BinaryOperator& op : kBinaryOperators)
      if (op.token == t.kind) return in_constraint_ && !in_constraints(op) ? nullptr : &op;
    return nullptr;
  }

  // A constraint compares atoms: arithmetic, set and range operators end it (as the statement's
  // end then reports).
  static bool in_constraints(const BinaryOperator& op) { return op.level <= kComparisonLevel; }

  NodePtr right_operand(const BinaryOperator& op) {
    if (op.assoc != Assoc::Right) return binary_expression(op.level + 1);
    Nest nest(*this);  // `a => b => ...` recurses once per operator
    return binary_expression(op.level);
  }

  static NodePtr combine(const BinaryOperator& op, SourcePos p, NodePtr left, NodePtr right) {
    if (op.token == Tok::Arrow)
      return std::make_unique<Implication>(p, std::move(left), std::move(right));
    if (!op.op)
      return std::make_unique<Logical>(p, op.token == Tok::And, std::move(left), std::move(right));
    return std::make_unique<Binary>(p, *op.op, std::move(left), std::move(right));
  }

  // `a < b < c` is an error with a hint; a 'not in' after a comparison is left to the
  // statement's end to reject, as the grammar has always done.
  void reject_chained_comparison() {
    const BinaryOperator* next = binary_operator_here();
    if (next && next->level == kComparisonLevel && next->token != Tok::Not) {
      error_here("comparisons do not chain; write 'a < b and b < c'");
      throw Abort{};
    }
  }

  // In a constraint, 'not in' never starts a negation: `require not in [x]` fails at the 'not'.
  bool prefix_not_here() const {
    return check(Tok::Not) && !(in_constraint_ && peek(1).kind == Tok::In);
  }

  // 'not' binds looser than the comparisons: `not a == b` is `not (a == b)`.
  NodePtr not_expression() {
    Nest nest(*this);
    SourcePos p = position(advance());
    return std::make_unique<Unary>(p, Op::Not, binary_expression(kNotLevel));
  }

  // unary := '-' unary | postfix
  NodePtr unary() {
    if (check(Tok::Minus)) {
      Nest nest(*this);
      const Token& t = advance();
      // Fold negative literals so that -9223372036854775808 is an int (constraints never did).
      if (!in_constraint_ && check(Tok::Int) && peek().text == "9223372036854775808") {
        advance();
        return std::make_unique<Literal>(position(t), Value::integer(INT64_MIN));
      }
      return std::make_unique<Unary>(position(t), Op::Neg, unary());
    }
    if (in_constraint_) return primary();  // a call or field after an atom ends the constraint
    return postfix(primary());
  }

  // postfix := primary {'(' args ')' | '[' expression ']' | '.' NAME ['(' args ')']}
  // A '(' or '[' on a new line starts a new statement instead.
  NodePtr postfix(NodePtr e) {
    for (;;) {
      if (check(Tok::LParen) && !peek().newline_before) {
        auto call = std::make_unique<Call>(position(advance()));
        call->callee = std::move(e);
        arguments(call->args);
        e = std::move(call);
      } else if (check(Tok::LBracket) && !peek().newline_before) {
        auto index = std::make_unique<Index>(position(advance()));
        index->object = std::move(e);
        index->key = expression();
        expect(Tok::RBracket, "after the index");
        e = std::move(index);
      } else if (check(Tok::Dot)) {
        advance();
        if (!name_like()) {
          error_here("expected a field name after '.'");
          throw Abort{};
        }
        const Token& name = advance();
        if (check(Tok::LParen) && !peek().newline_before) {
          auto call = std::make_unique<MethodCall>(position(name));
          advance();
          call->object = std::move(e);
          call->name = std::string(name.text);
          call->function = reference(call->name, position(name));
          // A method name need not be a defined function: the object may have the field.
          if (dynamic_cast<GlobalRef*>(call->function.get())) uses_.pop_back();
          arguments(call->args);
          e = std::move(call);
        } else {
          auto field = std::make_unique<Field>(position(name));
          field->object = std::move(e);
          field->name = std::string(name.text);
          e = std::move(field);
        }
      } else {
        return e;
      }
    }
  }

  // args := [arg {',' arg}] ')' ; arg := expression | NAME ':' expression
  void arguments(Arguments& args) {
    bool saved = no_record_;
    no_record_ = false;
    if (!check(Tok::RParen)) {
      do {
        if (check(Tok::RParen)) break;  // trailing comma
        if (name_like() && peek(1).kind == Tok::Colon) {
          const Token& name = advance();
          advance();
          std::string n(name.text);
          for (const std::string& k : args.keyword_names)
            if (k == n) {
              error_pos(position(name), "keyword argument '" + n + "' given twice");
              throw Abort{};
            }
          args.keyword_names.push_back(n);
          args.keyword_pos.push_back(position(name));
          args.keyword_values.push_back(expression());
        } else {
          if (!args.keyword_names.empty()) {
            error_here("positional argument after keyword arguments");
            throw Abort{};
          }
          args.positional.push_back(expression());
        }
      } while (match(Tok::Comma));
    }
    no_record_ = saved;
    expect(Tok::RParen, "after the arguments");
  }

  // primary := INT | FLOAT | STRING | 'true' | 'false' | 'nil' | NAME | '(' expression ')'
  //          | list | record | 'fn' function_rest | if_expr
  NodePtr primary() {
    const Token& t = peek();
    SourcePos p = position(t);
    switch (t.kind) {
      case Tok::Int:
      case Tok::Float:
        advance();
        return std::make_unique<Literal>(p, number_value(t));
      case Tok::String:
        advance();
        if (in_constraint_) return std::make_unique<Literal>(p, make_string(unescaped(t)));
        return string_literal(t);
      case Tok::True:
        advance();
        return std::make_unique<Literal>(p, Value::boolean(true));
      case Tok::False:
        advance();
        return std::make_unique<Literal>(p, Value::boolean(false));
      case Tok::Nil:
        advance();
        return std::make_unique<Literal>(p, Value());
      case Tok::Ident:
        advance();
        if (in_constraint_) return std::make_unique<ConstraintWord>(p, std::string(t.text));
        return reference(std::string(t.text), p);
      case Tok::LParen: {
        advance();
        bool saved = no_record_;
        no_record_ = false;
        NodePtr e = expression();
        no_record_ = saved;
        expect(Tok::RParen, "to close the parenthesis");
        if (in_constraint_) return std::make_unique<Parenthesised>(p, std::move(e));
        return e;
      }
      case Tok::LBracket:
        return list_literal();
      case Tok::LBrace:
        if (!no_record_ || record_ahead()) return record_literal();
        break;
      case Tok::Fn:
        advance();
        return function_rest("", p, false);
      case Tok::If:
        return if_expr();
      case Tok::Error:
        error_at(t, "");
        advance();
        throw Abort{};
      default:
        break;
    }
    error_here(in_constraint_ ? kNotAnAtom : "expected an expression");
    throw Abort{};
  }

  Value number_value(const Token& t) {
    std::string digits;
    for (char c : t.text)
      if (c != '_') digits += c;
    if (t.kind == Tok::Int) {
      int64_t v = 0;
      auto [ptr, ec] = std::from_chars(digits.data(), digits.data() + digits.size(), v);
      if (ec != std::errc()) {
        error_pos(position(t), "integer literal " + std::string(t.text) + " is too large");
        throw Abort{};
      }
      return Value::integer(v);
    }
    double v = std::strtod(digits.c_str(), nullptr);
    if (!std::isfinite(v)) {
      error_pos(position(t), "number literal " + std::string(t.text) + " is too large");
      throw Abort{};
    }
    return Value::number(v);
  }

  // list := '[' [expression {',' expression}] [','] ']'
  NodePtr list_literal() {
    auto node = std::make_unique<ListLiteral>(position(advance()));
    bool saved = no_record_;
    no_record_ = false;
    while (!check(Tok::RBracket)) {
      node->items.push_back(expression());
      if (!match(Tok::Comma)) break;
    }
    no_record_ = saved;
    expect(Tok::RBracket, "to close the list");
    return node;
  }

  // record := '{' [field {',' field}] [','] '}' ; field := (NAME | STRING) ':' expression
  NodePtr record_literal() {
    auto node = std::make_unique<RecordLiteral>(position(advance()));
    bool saved = no_record_;
    no_record_ = false;
    while (!check(Tok::RBrace)) {
      if (!name_like() && !check(Tok::String)) {
        error_here("expected a field name in the record");
        throw Abort{};
      }
      const Token& name = advance();
      std::string n(name.text);
      for (const std::string& k : node->names)
        if (k == n) {
          error_pos(position(name), "field '" + n + "' given twice");
          throw Abort{};
        }
      expect(Tok::Colon, "after the field name");
      node->names.push_back(n);
      node->values.push_back(expression());
      if (!match(Tok::Comma)) break;
    }
    no_record_ = saved;
    expect(Tok::RBrace, "to close the record");
    return node;
  }

  // if_expr := 'if' expression block ['else' (if_expr | block)]
  NodePtr if_expr() {
    Nest nest(*this);
    auto node = std::make_unique<If>(position(advance()));
    node->condition = expression_no_record();
    node->then_branch = block("after the condition");
    if (match(Tok::Else)) {
      if (check(Tok::If))
        node->else_branch = if_expr();
      else
        node->else_branch = block("after 'else'");
    }
    return node;
  }

  // A string token's contents: escapes, and ${expression} parts parsed in the current scope.
  NodePtr string_literal(const Token& t) {
    SourcePos p = position(t);
    std::string_view s = t.text;
    auto interp = std::make_unique<Interpolation>(p);
    size_t text_start = 0;
    auto add_text_up_to = [&](size_t end) {
      std::string text = unescaped(t, text_start, end);
      if (!text.empty()) interp->parts.push_back(std::make_unique<Literal>(p, make_string(text)));
    };
    for (size_t i = 0; i < s.size(); ++i) {
      if (s[i] == '\\') {
        ++i;  // an escaped '$' starts no interpolation
        continue;
      }
      if (s[i] != '$' || i + 1 >= s.size() || s[i + 1] != '{') continue;
      add_text_up_to(i);
      size_t open = i + 2, close = interpolation_end(s, open);
      if (close >= s.size()) {
        error_pos(column_of(t, i), "unterminated '${' in string");
        throw Abort{};
      }
      interp->parts.push_back(sub_expression(t.offset + 1 + open, t.offset + 1 + close, t.line,
                                             t.col + 1 + static_cast<int>(open)));
      i = close;
      text_start = close + 1;
    }
    add_text_up_to(s.size());
    if (interp->parts.empty()) return std::make_unique<Literal>(p, make_string(""));
    if (interp->parts.size() == 1 && dynamic_cast<Literal*>(interp->parts[0].get()))
      return std::move(interp->parts[0]);
    return interp;
  }

  // The index of the '}' that closes a '${' whose expression starts at `open`, or s.size().
  static size_t interpolation_end(std::string_view s, size_t open) {
    size_t close = open;
    int depth = 1;
    while (close < s.size()) {
      if (s[close] == '"') {  // skip a nested string
        for (++close; close < s.size() && s[close] != '"'; ++close)
          if (s[close] == '\\') ++close;
      } else if (s[close] == '{')
        ++depth;
      else if (s[close] == '}' && --depth == 0)
        break;
      ++close;
    }
    return std::min(close, s.size());
  }

  // The text t.text[begin, end) of a string token with its escapes replaced; an unknown escape
  // is a syntax error at its backslash.
  std::string unescaped(const Token& t, size_t begin = 0, size_t end = std::string::npos) {
    std::string_view raw = t.text.substr(begin, end - begin);
    Unescaped u = unescape(raw);
    if (u.bad == std::string::npos) return std::move(u.text);
    char e = u.bad + 1 < raw.size() ? raw[u.bad + 1] : '\0';
    error_pos(column_of(t, begin + u.bad), std::string("unknown escape '\\") + e + "' in string");
    throw Abort{};
  }

  // The position of byte i of a string token's contents (after the opening quote).
  SourcePos column_of(const Token& t, size_t i) const {
    return SourcePos{program_.source.get(), t.line, t.col + 1 + static_cast<int>(i)};
  }

  NodePtr sub_expression(size_t begin, size_t end, int line, int col) {
    std::vector<Token> saved_tokens = std::move(tokens_);
    size_t saved_pos = pos_;
    tokens_ = lex(*program_.source, begin, end, line, col);
    pos_ = 0;
    NodePtr e;
    try {
      if (check(Tok::End)) {
        error_here("empty '${}' in string");
        throw Abort{};
      }
      e = expression();
      if (!check(Tok::End)) {
        error_here("expected '}' to end the interpolation");
        throw Abort{};
      }
    } catch (...) {
      tokens_ = std::move(saved_tokens);
      pos_ = saved_pos;
      throw;
    }
    tokens_ = std::move(saved_tokens);
    pos_ = saved_pos;
    return e;
  }

  // ---- spaces ---------------------------------------------------------------------------
  // space_statement := 'space' NAME '{' {factor | require} '}'
  // factor := NAME ':' ('[' level {',' level} ']' | expression) ; level := NAME | STRING | number
  // require := 'require' condition
  NodePtr space_statement() {
    advance();
    const Token& name = expect(Tok::Ident, "after 'space'");
    auto node = std::make_unique<SpaceDeclaration>(position(name));
    node->name = std::string(name.text);
    expect(Tok::LBrace, "after the space name");
    while (!check(Tok::RBrace) && !check(Tok::End)) {
      if (match(Tok::Semicolon)) continue;
      if (match(Tok::Require)) {
        size_t start = peek().offset;
        SpaceSpec::Cond c = constraint();
        c.text = program_.source->text.substr(start, token_end(tokens_[pos_ - 1]) - start);
        node->constraints.push_back(std::move(c));
      } else {
        factor(*node);
      }
      end_statement();
    }
    expect(Tok::RBrace, "to close the space");
    auto let = std::make_unique<Let>(position(name));
    let->value = std::move(node);
    let->decl = declare(std::string(name.text), position(name), false);
    return let;
  }

  void factor(SpaceDeclaration& space) {
    const Token& name = expect(Tok::Ident, "for a factor (or 'require')");
    SpaceDeclaration::FactorNode f;
    f.name = std::string(name.text);
    f.pos = position(name);
    for (const auto& other : space.factors)
      if (other.name == f.name) {
        error_pos(position(name), "factor '" + f.name + "' declared twice");
        throw Abort{};
      }
    expect(Tok::Colon, "after the factor name");
    if (check(Tok::LBracket)) {
      advance();
      while (!check(Tok::RBracket)) {
        const Token& level = peek();
        SourcePos lp = position(level);
        bool negative = false;
        if (level.kind == Tok::Minus) {
          negative = true;
          advance();
        }
        const Token& v = peek();
        Value value;
        if (v.kind == Tok::Ident && !negative)
          value = make_string(std::string(v.text));
        else if (v.kind == Tok::String && !negative)
          value = make_string(unescaped(v));
        else if (v.kind == Tok::Int || v.kind == Tok::Float) {
          value = number_value(v);
          if (negative)
            value =
                value.is_int() ? Value::integer(-value.as_int()) : Value::number(-value.as_float());
        } else if ((v.kind == Tok::True || v.kind == Tok::False) && !negative)
          value = Value::boolean(v.kind == Tok::True);
        else {
          error_here(
              "levels in [...] are bare words, strings or numbers (to compute levels, "
              "bind them to a name and write 'factor: name')");
          throw Abort{};
        }
        advance();
        f.literal.push_back(value);
        f.literal_pos.push_back(lp);
        if (!match(Tok::Comma)) break;
      }
      expect(Tok::RBracket, "to close the level list");
    } else {
      f.levels = expression();
    }
    space.factors.push_back(std::move(f));
  }

  // ---- constraints -------------------------------------------------------------------------
  // require := 'require' expression, where '=>' is implication, names are bare words and strings
  // are not interpolated. The tree is then analysed into a Cond: condition := a => b | a or b
  // | a and b | not a | atom cmp atom | atom ['not'] in '[' atom {',' atom} ']' | atom, where
  // atom := word | level literal | '-' number | '(' condition ')'. What is not a constraint is
  // reported at its first offending token, with what the constraint grammar expected there.
  using Cond = SpaceSpec::Cond;

  static constexpr const char* kNotAnAtom = "expected a factor, a level or '(' in the constraint";
  static constexpr const char* kStatementEnd = "expected a new line or ';' after the statement";
  static constexpr const char* kListEnd = "expected ']' to close the list";
  static constexpr const char* kNotAList = "expected '[' after 'in' (a list of levels)";

  struct Violation {
    SourcePos pos;
    const char* message;
  };

  Cond constraint() {
    NodePtr e = expression_with(in_constraint_, true);
    first_violation_.reset();
    Cond c = condition_of(*e);
    if (first_violation_) {
      error_at(token_at(first_violation_->pos), first_violation_->message);
      throw Abort{};
    }
    return c;
  }

  // Only the earliest problem is reported, as a parser reading left to right would.
  void violation(SourcePos p, const char* message) {
    auto& v = first_violation_;
    if (!v || p.line < v->pos.line || (p.line == v->pos.line && p.col < v->pos.col))
      v = Violation{p, message};
  }

  Cond condition_of(const Node& n) {
    if (auto* paren = dynamic_cast<const Parenthesised*>(&n)) return condition_of(*paren->inner);
    if (auto* i = dynamic_cast<const Implication*>(&n))
      return joined(Cond::Kind::Implies, n.pos, condition_of(*i->left), condition_of(*i->right));
    if (auto* l = dynamic_cast<const Logical*>(&n))
      return joined(l->is_and ? Cond::Kind::And : Cond::Kind::Or, n.pos, condition_of(*l->left),
                    condition_of(*l->right));
    if (auto* u = dynamic_cast<const Unary*>(&n); u && u->op == Op::Not)
      return negated(condition_of(*u->operand), n.pos);
    if (auto* b = dynamic_cast<const Binary*>(&n)) {
      if (b->op == Op::In || b->op == Op::NotIn) return membership(*b);
      if (const char* op = comparison_text(b->op))
        return joined(Cond::Kind::Compare, n.pos, atom_of(*b->left, kStatementEnd),
                      atom_of(*b->right, kStatementEnd), op);
    }
    return atom_of(n, kStatementEnd);
  }

  static const char* comparison_text(Op op) {
    switch (op) {
      case Op::Eq:
      case Op::Ne:
      case Op::Lt:
      case Op::Le:
      case Op::Gt:
      case Op::Ge:
        return op_text(op);
      default:
        return nullptr;
    }
  }

  static Cond joined(Cond::Kind kind, SourcePos p, Cond left, Cond right, std::string op = "") {
    Cond c;
    c.kind = kind;
    c.pos = p;
    c.op = std::move(op);
    c.kids.push_back(std::move(left));
    c.kids.push_back(std::move(right));
    return c;
  }

  static Cond negated(Cond kid, SourcePos p) {
    Cond c;
    c.kind = Cond::Kind::Not;
    c.pos = p;
    c.kids.push_back(std::move(kid));
    return c;
  }

  // `a in [...]`, and `a not in [...]` as not (a in [...]); both placed at the 'in'.
  Cond membership(const Binary& b) {
    SourcePos at_in = b.pos;
    if (b.op == Op::NotIn) at_in = position(*(&token_at(b.pos) + 1));
    Cond c = joined(Cond::Kind::In, at_in, atom_of(*b.left, kStatementEnd), level_list(*b.right));
    return b.op == Op::NotIn ? negated(std::move(c), at_in) : c;
  }

  Cond level_list(const Node& n) {
    if (auto* list = dynamic_cast<const ListLiteral*>(&n)) {
      Cond c;
      c.kind = Cond::Kind::List;
      c.pos = n.pos;
      for (const NodePtr& item : list->items) c.kids.push_back(atom_of(*item, kListEnd));
      return c;
    }
    violation(first_pos(n), kNotAList);  // a Parenthesised node's pos is its '('
    return Cond{};
  }

  // An atom; an operator after a complete atom (in a list item) gets `after_atom`'s message.
  Cond atom_of(const Node& n, const char* after_atom) {
    Cond c;
    c.pos = n.pos;
    if (auto* paren = dynamic_cast<const Parenthesised*>(&n)) return condition_of(*paren->inner);
    if (auto* w = dynamic_cast<const ConstraintWord*>(&n)) {
      c.kind = Cond::Kind::Name;
      c.name = w->word;
      return c;
    }
    if (auto* lit = dynamic_cast<const Literal*>(&n); lit && !lit->value.is_nil()) {
      c.kind = Cond::Kind::Literal;
      c.literal = lit->value;
      return c;
    }
    if (auto* u = dynamic_cast<const Unary*>(&n); u && u->op == Op::Neg) {
      auto* number = dynamic_cast<const Literal*>(u->operand.get());
      if (!number || !(number->value.is_int() || number->value.is_float())) {
        violation(first_pos(*u->operand), "expected a number after '-'");
        return c;
      }
      c.kind = Cond::Kind::Literal;
      const Value& v = number->value;
      c.literal = v.is_int() ? Value::integer(-v.as_int()) : Value::number(-v.as_float());
      return c;
    }
    if (const Node* left = left_operand(n)) {  // a condition where a level belongs
      atom_of(*left, after_atom);
      violation(n.pos, after_atom);
      return c;
    }
    violation(first_pos(n), kNotAnAtom);
    return c;
  }

  // The left operand of a binary operator (whose pos is the operator's), else null.
  static const Node* left_operand(const Node& n) {
    if (auto* b = dynamic_cast<const Binary*>(&n)) return b->left.get();
    if (auto* l = dynamic_cast<const Logical*>(&n)) return l->left.get();
    if (auto* i = dynamic_cast<const Implication*>(&n)) return i->left.get();
    return nullptr;
  }

  static SourcePos first_pos(const Node& n) {
    const Node* left = left_operand(n);
    return left ? first_pos(*left) : n.pos;
  }

  // The token a node's position was taken from.
  const Token& token_at(SourcePos p) const {
    for (const Token& t : tokens_)
      if (t.line == p.line && t.col == p.col) return t;
    return peek();
  }

  Program& program_;
  Module& module_;
  const std::function<bool(const std::string&)>& is_builtin_;
  std::vector<Token> tokens_;
  size_t pos_ = 0;
  FunctionState* fn_ = nullptr;
  std::map<FunctionDecl*, int> next_slot_;
  std::vector<Diagnostic> errors_;
  bool gave_up_ = false;
  bool no_record_ = false;
  bool in_constraint_ = false;  // parsing a `require` condition
  std::optional<Violation> first_violation_;
  int nesting_ = 0;
  std::vector<std::pair<std::string, SourcePos>> uses_;
  std::vector<std::string> local_names_seen_;
};

}  // namespace

void parse_program(Program& program, Module& module,
                   const std::function<bool(const std::string&)>& is_builtin) {
  Parser(program, module, is_builtin).run();
}

}  // namespace tess::lang
