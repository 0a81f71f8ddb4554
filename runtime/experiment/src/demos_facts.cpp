// The dataset attributes demos writes and training reads: env_args, instruction_vocab,
// instructions, planner.
#include "tess/experiment/demos_facts.hpp"

#include <algorithm>
#include <nlohmann/json.hpp>
#include <stdexcept>

namespace tess::experiment {

using nlohmann::json;

namespace {

json scene_json(const sim::SceneSpec& s) {
  json objects = json::array(), receptacles = json::array(), buttons = json::array();
  for (const auto& o : s.objects) objects.push_back(o.name);
  for (const auto& r : s.receptacles) receptacles.push_back(r.name);
  for (const auto& b : s.buttons) buttons.push_back(b.name);
  return {{"objects", objects},         {"receptacles", receptacles}, {"buttons", buttons},
          {"table_half", s.table_half}, {"max_yaw", s.max_yaw},       {"sleep", s.sleep}};
}

}  // namespace

std::vector<int> vocabulary_levels(const Vocabulary& vocab, const std::vector<std::string>& names) {
  if (names.size() != vocab.size())
    throw std::invalid_argument(std::to_string(names.size()) + " instruction levels for " +
                                std::to_string(vocab.size()) + " slots");
  std::vector<int> levels;
  for (size_t s = 0; s < vocab.size(); ++s) {
    auto pos = std::find(vocab[s].begin(), vocab[s].end(), names[s]);
    if (pos == vocab[s].end())
      throw std::invalid_argument("level " + names[s] + " not in slot " + std::to_string(s));
    levels.push_back(static_cast<int>(pos - vocab[s].begin()));
  }
  return levels;
}

std::string tuple_key(const std::vector<std::string>& levels) {
  std::string key;
  for (const auto& n : levels) key += (key.empty() ? "" : "|") + n;
  return key;
}

int DemosFacts::entities() const {
  return static_cast<int>(scene.objects.size() + scene.receptacles.size() + scene.buttons.size());
}

json env_args(const DemosFacts& f) {
  return {{"env_name", f.task},
          {"type", "tessera"},
          {"env_kwargs",
           {{"scene", scene_json(f.scene)},
            {"controller", "OSC_POSE"},
            {"control_freq", 20},
            {"horizon", f.episode.horizon},
            {"camera_names",
             f.episode.render ? json{"agentview", "robot0_eye_in_hand"} : json::array()},
            {"camera_height", f.scene.camera.height},
            {"camera_width", f.scene.camera.width},
            {"planner", planner::describe(f.planner)}}}};
}

data::DatasetInfo dataset_info(const DemosFacts& f, const std::string& key) {
  data::DatasetInfo info;
  info.env_args = env_args(f).dump();
  info.key = key;
  info.attributes["instruction_vocab"] = json(f.vocab).dump();
  info.attributes["instructions"] = json(f.instructions).dump();
  info.attributes["planner"] = planner::describe(f.planner);
  return info;
}

DemosFacts demos_facts(const data::Dataset& d) { return demos_facts(d.info(), d.path()); }

DemosFacts demos_facts(const data::DatasetInfo& info, const std::string& path) {
  const auto& attrs = info.attributes;
  auto vocab = attrs.find("instruction_vocab"), table = attrs.find("instructions");
  if (vocab == attrs.end() || table == attrs.end())
    throw data::DataError(path + ": data: no instruction attributes (not made by demos())");
  DemosFacts f;
  try {
    f.vocab = json::parse(vocab->second).get<Vocabulary>();
    f.instructions =
        json::parse(table->second).get<std::map<std::string, std::vector<std::string>>>();
  } catch (const json::exception& e) {
    throw data::DataError(path + ": data: malformed instruction attributes: " + e.what());
  }
  try {
    const json env = json::parse(info.env_args);
    f.task = env.at("env_name").get<std::string>();
    const json& kw = env.at("env_kwargs");
    const json& s = kw.at("scene");
    f.scene = sim::select_scene(s.at("objects").get<std::vector<std::string>>(),
                                s.at("receptacles").get<std::vector<std::string>>(),
                                s.at("buttons").get<std::vector<std::string>>());
    f.scene.table_half = s.at("table_half").get<double>();
    f.scene.max_yaw = s.at("max_yaw").get<double>();
    f.scene.sleep = s.at("sleep").get<bool>();
    f.scene.camera.height = kw.at("camera_height").get<int>();
    f.scene.camera.width = kw.at("camera_width").get<int>();
    f.episode.horizon = kw.at("horizon").get<int>();
    f.episode.render = !kw.at("camera_names").empty();
  } catch (const json::exception& e) {
    throw data::DataError(path + ": data: malformed env_args: " + e.what());
  }
  return f;
}

}  // namespace tess::experiment
