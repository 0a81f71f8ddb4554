// Checkpoint serialisation: a little-endian byte buffer, checked on every read.
#include "tess/nn/checkpoint.hpp"

#include <cstring>
#include <fstream>
#include <sstream>

#include "tess/base/atomic_file.hpp"
#include "tess/base/fnv1a.hpp"
#include "tess/nn/observation.hpp"
#include "tess/nn/rng.hpp"

namespace tess::nn {

namespace {

constexpr char kMagic[8] = {'T', 'E', 'S', 'S', 'P', 'O', 'L', '\0'};
constexpr char kTrainingMagic[8] = {'T', 'E', 'S', 'S', 'T', 'R', 'N', '\0'};
constexpr char kEncoderMagic[8] = {'T', 'E', 'S', 'S', 'E', 'N', 'C', '\0'};
constexpr uint32_t kEncoderVersion = 1;

class Writer {
 public:
  template <class T>
  void pod(const T& v) {
    buf_.append(reinterpret_cast<const char*>(&v), sizeof(T));
  }
  void str(const std::string& s) {
    pod<uint64_t>(s.size());
    buf_ += s;
  }
  void floats(const Eigen::VectorXf& v) {
    pod<uint64_t>(static_cast<uint64_t>(v.size()));
    buf_.append(reinterpret_cast<const char*>(v.data()),
                sizeof(float) * static_cast<size_t>(v.size()));
  }
  std::string& bytes() { return buf_; }

 private:
  std::string buf_;
};

class Reader {
 public:
  Reader(const std::string& path, const char* p, size_t n) : path_(path), p_(p), n_(n) {}
  template <class T>
  T pod() {
    T v;
    need(sizeof(T));
    std::memcpy(&v, p_ + at_, sizeof(T));
    at_ += sizeof(T);
    return v;
  }
  std::string str() {
    const uint64_t n = pod<uint64_t>();
    need(n);
    std::string s(p_ + at_, n);
    at_ += n;
    return s;
  }
  Eigen::VectorXf floats() {
    const uint64_t n = pod<uint64_t>();
    need(n * sizeof(float));
    Eigen::VectorXf v(static_cast<Eigen::Index>(n));
    std::memcpy(v.data(), p_ + at_, n * sizeof(float));
    at_ += n * sizeof(float);
    return v;
  }
  bool done() const { return at_ == n_; }
  [[noreturn]] void fail(const std::string& what) const {
    throw CheckpointError("checkpoint '" + path_ + "': " + what);
  }

 private:
  void need(uint64_t n) const {
    if (n > n_ - at_) fail("truncated payload at byte " + std::to_string(at_));
  }
  std::string path_;
  const char* p_;
  size_t n_, at_ = 0;
};

void write_config(Writer& w, const PolicyConfig& c) {
  for (int v : {c.obs_tokens, c.obs_dim, c.proprio_dim, c.action_dim, c.chunk, c.width, c.heads,
                c.qformer_layers, c.head_layers, c.mlp_ratio})
    w.pod<int32_t>(v);
  w.pod<uint32_t>(static_cast<uint32_t>(c.levels.size()));
  for (int l : c.levels) w.pod<int32_t>(l);
  w.pod<uint8_t>(c.relative_positions ? 1 : 0);
}

// Version 1 checkpoints predate relative_positions (always off there).
PolicyConfig read_config(Reader& r, uint32_t version) {
  PolicyConfig c;
  for (int* f : {&c.obs_tokens, &c.obs_dim, &c.proprio_dim, &c.action_dim, &c.chunk, &c.width,
                 &c.heads, &c.qformer_layers, &c.head_layers, &c.mlp_ratio})
    *f = r.pod<int32_t>();
  const uint32_t n = r.pod<uint32_t>();
  if (n > 1024) r.fail("implausible number of instruction slots " + std::to_string(n));
  for (uint32_t i = 0; i < n; ++i) c.levels.push_back(r.pod<int32_t>());
  if (version >= 2) {
    const uint8_t rel = r.pod<uint8_t>();
    if (rel > 1) r.fail("relative_positions flag is " + std::to_string(rel) + ", expected 0 or 1");
    c.relative_positions = rel == 1;
  }
  try {
    c.validate();
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  return c;
}

void write_normalizer(Writer& w, const Normalizer& n) {
  w.floats(n.mean);
  w.floats(n.scale);
}

Normalizer read_normalizer(Reader& r, int dim, const char* what) {
  Normalizer n;
  n.mean = r.floats();
  n.scale = r.floats();
  if (n.mean.size() != dim || n.scale.size() != dim)
    r.fail(std::string(what) + " normalisation has " + std::to_string(n.mean.size()) +
           " dims, expected " + std::to_string(dim));
  return n;
}

void write_pose_encoder(Writer& w, const PoseEncoder& e) {
  const PoseEncoderConfig& c = e.config();
  for (int v : {c.height, c.width, c.cameras, c.channels, c.features, c.hidden, c.targets, c.steps,
                c.batch})
    w.pod<int32_t>(v);
  w.pod<double>(c.lr);
  w.pod<uint64_t>(c.seed);
  write_normalizer(w, e.targets);
  w.floats(e.params().value);
}

std::shared_ptr<PoseEncoder> read_pose_encoder(Reader& r) {
  PoseEncoderConfig c;
  for (int* f : {&c.height, &c.width, &c.cameras, &c.channels, &c.features, &c.hidden, &c.targets,
                 &c.steps, &c.batch})
    *f = r.pod<int32_t>();
  c.lr = r.pod<double>();
  c.seed = r.pod<uint64_t>();
  std::shared_ptr<PoseEncoder> e;
  try {
    c.validate();
    if (c.height > 4096 || c.width > 4096 || c.cameras > 16 || c.channels > 4096 ||
        c.features > 4096 || c.hidden > 65536 || c.targets > 65536)
      throw std::invalid_argument("implausible sizes");
    e = std::make_shared<PoseEncoder>(c);
  } catch (const std::invalid_argument& err) {
    r.fail(std::string("pose encoder: ") + err.what());
  }
  e->targets = read_normalizer(r, c.targets, "pose encoder targets");
  const Eigen::VectorXf v = r.floats();
  if (static_cast<size_t>(v.size()) != e->params().size())
    r.fail("pose encoder: " + std::to_string(v.size()) + " weights, its network has " +
           std::to_string(e->params().size()));
  if (!v.allFinite()) r.fail("pose encoder: non-finite weights");
  e->params().value = v;
  return e;
}

// The policy's part of a payload; read_policy is its inverse.
void write_policy(Writer& w, const Policy& policy, const std::string* description = nullptr) {
  write_config(w, policy.config);
  write_normalizer(w, policy.norm.obs);
  write_normalizer(w, policy.norm.proprio);
  write_normalizer(w, policy.norm.action);
  const Params<float>& p = policy.model->params();
  w.pod<uint64_t>(p.entries().size());
  for (const ParamEntry& e : p.entries()) {
    w.str(e.name);
    w.pod<int32_t>(e.rows);
    w.pod<int32_t>(e.cols);
  }
  w.floats(p.value);
  w.pod<int64_t>(policy.optimizer.step);
  w.floats(policy.optimizer.m);
  w.floats(policy.optimizer.v);
  w.floats(policy.ema);
  w.floats(Eigen::Map<const Eigen::VectorXf>(policy.losses.data(),
                                             static_cast<Eigen::Index>(policy.losses.size())));
  w.pod<uint8_t>(policy.encoder ? 1 : 0);
  if (policy.encoder) {
    const EncoderConfig& e = *policy.encoder;
    for (int v : {e.height, e.width, e.patch, e.cameras, e.hidden, e.features}) w.pod<int32_t>(v);
    w.pod<uint64_t>(e.seed);
  }
  w.pod<uint8_t>(policy.pose_encoder ? 1 : 0);
  if (policy.pose_encoder) {
    write_pose_encoder(w, *policy.pose_encoder);
    w.pod<int64_t>(policy.encoder_optimizer.step);
    w.floats(policy.encoder_optimizer.m);
    w.floats(policy.encoder_optimizer.v);
  }
  w.str(description ? *description : policy.description);
}

Policy read_policy(Reader& r, uint32_t version) {
  const PolicyConfig cfg = read_config(r, version);
  Policy policy(cfg);
  policy.norm.obs = read_normalizer(r, cfg.obs_dim, "obs");
  policy.norm.proprio = read_normalizer(r, cfg.proprio_dim, "proprio");
  policy.norm.action = read_normalizer(r, cfg.action_dim, "action");
  Params<float>& p = policy.model->params();
  const uint64_t n = r.pod<uint64_t>();
  if (n != p.entries().size())
    r.fail(std::to_string(n) + " parameter tensors, the network has " +
           std::to_string(p.entries().size()));
  for (const ParamEntry& e : p.entries()) {
    const std::string name = r.str();
    const int rows = r.pod<int32_t>(), cols = r.pod<int32_t>();
    if (name != e.name || rows != e.rows || cols != e.cols)
      r.fail("parameter '" + name + "' " + std::to_string(rows) + "x" + std::to_string(cols) +
             " where the network has '" + e.name + "' " + std::to_string(e.rows) + "x" +
             std::to_string(e.cols));
  }
  p.value = r.floats();
  if (static_cast<size_t>(p.value.size()) != p.size())
    r.fail("parameter values do not match the parameter table");
  policy.optimizer.step = r.pod<int64_t>();
  policy.optimizer.m = r.floats();
  policy.optimizer.v = r.floats();
  policy.ema = r.floats();
  for (const Eigen::VectorXf* v : {&policy.optimizer.m, &policy.optimizer.v, &policy.ema})
    if (v->size() != 0 && static_cast<size_t>(v->size()) != p.size())
      r.fail("optimizer or EMA state has the wrong size");
  const Eigen::VectorXf losses = r.floats();
  policy.losses.assign(losses.data(), losses.data() + losses.size());
  if (r.pod<uint8_t>()) {
    EncoderConfig e;
    for (int* f : {&e.height, &e.width, &e.patch, &e.cameras, &e.hidden, &e.features})
      *f = r.pod<int32_t>();
    e.seed = r.pod<uint64_t>();
    try {
      e.validate();
    } catch (const std::invalid_argument& err) {
      r.fail(err.what());
    }
    policy.encoder = e;
  }
  if (version >= 3 && r.pod<uint8_t>()) {
    if (policy.encoder) r.fail("both a random and a pretrained encoder");
    policy.pose_encoder = read_pose_encoder(r);
    // The policy reads the encoder's estimates, with its keypoints after each token's when
    // obs_dim says so.
    const int reads = cfg.obs_tokens * (reads_keypoints(cfg) ? kPoseDim : cfg.obs_dim);
    if (policy.pose_encoder->config().targets != reads)
      r.fail("the pose encoder estimates " + std::to_string(policy.pose_encoder->config().targets) +
             " numbers, the policy reads " + std::to_string(reads));
    if (version >= 5) {
      AdamWState& o = policy.encoder_optimizer;
      o.step = r.pod<int64_t>();
      o.m = r.floats();
      o.v = r.floats();
      for (const Eigen::VectorXf* v : {&o.m, &o.v})
        if (v->size() != 0 &&
            static_cast<size_t>(v->size()) != policy.pose_encoder->params().size())
          r.fail("the pose encoder's optimizer state has the wrong size");
    }
  }
  if (version >= 4) policy.description = r.str();
  if (!p.value.allFinite()) r.fail("non-finite parameter values");
  return policy;
}

// Magic, version, payload size, payload and checksum, to a temporary name renamed onto `path`;
// the temporary is removed when any step fails.
void write_framed(const std::string& path, const char (&magic)[8], uint32_t version,
                  const std::string& payload) {
  const uint64_t size = payload.size(), sum = base::fnv1a(payload.data(), payload.size());
  try {
    base::write_file_atomic(path, [&](std::ostream& out) {
      out.write(magic, sizeof magic);
      out.write(reinterpret_cast<const char*>(&version), sizeof version);
      out.write(reinterpret_cast<const char*>(&size), sizeof size);
      out.write(payload.data(), static_cast<std::streamsize>(payload.size()));
      out.write(reinterpret_cast<const char*>(&sum), sizeof sum);
    });
  } catch (const base::AtomicWriteError& e) {
    using Step = base::AtomicWriteError::Step;
    const std::string where = "checkpoint '" + path + "': ";
    if (e.step == Step::create)
      throw CheckpointError(where + "cannot open '" + e.temp + "' for writing");
    if (e.step == Step::write) throw CheckpointError(where + "write to '" + e.temp + "' failed");
    throw CheckpointError(where + "rename failed: " + e.reason);
  }
}

// A framed file's payload, its magic, size and checksum checked; `version` is set from the header.
std::string read_framed(const std::string& path, const char (&magic)[8], const char* what,
                        uint32_t max_version, uint32_t& version) {
  std::ifstream in(path, std::ios::binary);
  if (!in) throw CheckpointError("checkpoint '" + path + "': cannot open for reading");
  std::stringstream ss;
  ss << in.rdbuf();
  const std::string file = ss.str();
  Reader head(path, file.data(), file.size());
  const size_t header = sizeof magic + sizeof(uint32_t) + sizeof(uint64_t);
  if (file.size() < header + sizeof(uint64_t) || std::memcmp(file.data(), magic, sizeof magic) != 0)
    head.fail(std::string("not a tessera ") + what + " (bad magic)");
  uint64_t size, sum;
  std::memcpy(&version, file.data() + sizeof magic, sizeof version);
  std::memcpy(&size, file.data() + sizeof magic + sizeof version, sizeof size);
  if (version < 1 || version > max_version)
    head.fail("version " + std::to_string(version) + ", this build reads versions 1 to " +
              std::to_string(max_version));
  if (size != file.size() - header - sizeof(uint64_t))
    head.fail("payload size " + std::to_string(size) + " does not match the file size " +
              std::to_string(file.size()) + " (truncated or padded)");
  std::memcpy(&sum, file.data() + header + size, sizeof sum);
  if (base::fnv1a(file.data() + header, size) != sum)
    head.fail("checksum mismatch (the file is corrupt)");
  return file.substr(header, size);
}

}  // namespace

void save_policy(const Policy& policy, const std::string& path, const std::string* description) {
  Writer w;
  write_policy(w, policy, description);
  write_framed(path, kMagic, kCheckpointVersion, w.bytes());
}

Policy load_policy(const std::string& path) {
  uint32_t version;
  const std::string payload =
      read_framed(path, kMagic, "policy checkpoint", kCheckpointVersion, version);
  Reader r(path, payload.data(), payload.size());
  Policy policy = read_policy(r, version);
  if (!r.done()) r.fail("unexpected bytes after the loss curve");
  return policy;
}

void save_pose_encoder(const PoseEncoder& encoder, const std::string& path) {
  Writer w;
  write_pose_encoder(w, encoder);
  write_framed(path, kEncoderMagic, kEncoderVersion, w.bytes());
}

PoseEncoder load_pose_encoder(const std::string& path) {
  uint32_t version;
  const std::string payload =
      read_framed(path, kEncoderMagic, "pose encoder", kEncoderVersion, version);
  Reader r(path, payload.data(), payload.size());
  std::shared_ptr<PoseEncoder> e = read_pose_encoder(r);
  if (!r.done()) r.fail("unexpected bytes after the pose encoder");
  return *e;
}

// The policy in the current checkpoint version, then the training state.
void save_training(const Policy& policy, const TrainingState& s, const std::string& path) {
  Writer w;
  write_policy(w, policy);
  for (int64_t v : {s.step, s.steps}) w.pod<int64_t>(v);
  w.pod<uint64_t>(s.seed);
  w.pod<uint64_t>(s.order.size());
  for (uint64_t i : s.order) w.pod<uint64_t>(i);
  w.pod<uint64_t>(s.cursor);
  w.str(s.data_rng);
  w.str(s.noise_rng);
  w.pod<double>(s.loss_sum);
  w.pod<int64_t>(s.loss_n);
  write_framed(path, kTrainingMagic, kTrainingCheckpointVersion, w.bytes());
}

TrainingCheckpoint load_training(const std::string& path) {
  uint32_t version;
  const std::string payload =
      read_framed(path, kTrainingMagic, "training checkpoint", kTrainingCheckpointVersion, version);
  Reader r(path, payload.data(), payload.size());
  if (version != kTrainingCheckpointVersion)
    r.fail("version " + std::to_string(version) + ", from an older build (this one reads version " +
           std::to_string(kTrainingCheckpointVersion) + ")");
  TrainingCheckpoint c{read_policy(r, kCheckpointVersion), {}};
  TrainingState& s = c.state;
  s.step = r.pod<int64_t>();
  s.steps = r.pod<int64_t>();
  s.seed = r.pod<uint64_t>();
  const uint64_t n = r.pod<uint64_t>();
  if (n > payload.size() / sizeof(uint64_t))
    r.fail("implausible data order of " + std::to_string(n) + " windows");
  s.order.resize(n);
  for (uint64_t& i : s.order) {
    i = r.pod<uint64_t>();
    if (i >= n) r.fail("data order names window " + std::to_string(i) + " of " + std::to_string(n));
  }
  s.cursor = r.pod<uint64_t>();
  s.data_rng = r.str();
  s.noise_rng = r.str();
  try {
    Rng(0).set_state(s.data_rng);
    Rng(0).set_state(s.noise_rng);
  } catch (const std::invalid_argument& e) {
    r.fail(e.what());
  }
  s.loss_sum = r.pod<double>();
  s.loss_n = r.pod<int64_t>();
  if (!r.done()) r.fail("unexpected bytes after the training state");
  if (s.step < 0 || s.step > s.steps || s.cursor > n || s.loss_n < 0)
    r.fail("step " + std::to_string(s.step) + " of " + std::to_string(s.steps) + ", cursor " +
           std::to_string(s.cursor) + " of " + std::to_string(n) + ": out of range");
  return c;
}

Policy load_policy(const std::string& path, const PolicyConfig& expected) {
  Policy p = load_policy(path);
  if (!(p.config == expected))
    throw CheckpointError("checkpoint '" + path + "': made for a different network (" +
                          p.config.describe() + "), expected " + expected.describe());
  return p;
}

}  // namespace tess::nn
