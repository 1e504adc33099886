#include "skytrack/sim/scenario.hpp"

#include <yaml-cpp/yaml.h>

#include <cstdio>
#include <cstdlib>
#include <functional>

#include "skytrack/core/params.hpp"

namespace skytrack::sim {

WorldParams Scenario::default_world() {
  WorldParams w;
  // The covered passage of the default walk: 7 m long (north-south), closed, walkable.
  OccluderParams passage;
  passage.shape = "box";
  passage.n_m = 0.0;
  passage.e_m = 25.0;
  passage.length_m = 7.0;
  passage.width_m = 3.2;
  passage.height_m = 3.0;
  passage.color_rgb = {0.66, 0.60, 0.52};
  passage.walkable = true;
  OccluderParams hall;
  hall.shape = "box";
  hall.n_m = -25.0;
  hall.e_m = -20.0;
  hall.length_m = 10.0;
  hall.width_m = 8.0;
  hall.height_m = 6.0;
  hall.yaw_deg = 20.0;
  hall.color_rgb = {0.55, 0.55, 0.60};
  OccluderParams tower;
  tower.shape = "box";
  tower.n_m = 28.0;
  tower.e_m = -24.0;
  tower.length_m = 8.0;
  tower.width_m = 12.0;
  tower.height_m = 9.0;
  tower.color_rgb = {0.72, 0.66, 0.58};
  w.occluders = {passage, hall, tower};
  // A cloud: the sun dims to 35 % between 136 and 148 s (after the passage, which the walk reaches at
  // about 90-110 s depending on the seed).
  w.lighting.keyframes = {{0.0, 1.0, 1.0}, {130.0, 1.0, 1.0}, {136.0, 0.35, 0.8}, {148.0, 0.35, 0.8}, {154.0, 1.0, 1.0}};
  return w;
}

TargetParams Scenario::default_target() {
  TargetParams t;
  t.random_waypoints.area_half_m = 35.0;
  WaypointPass pass;
  pass.t_s = 60.0;
  pass.from_n_m = -6.5;
  pass.from_e_m = 25.0;
  pass.to_n_m = 6.5;
  pass.to_e_m = 25.0;
  pass.speed_m_s = 1.3;
  t.random_waypoints.passes = {pass};
  return t;
}

GimbalParams Scenario::default_gimbal() {
  GimbalParams g;
  g.initial_pitch_deg = -40.0;  // the target 6 m ahead of a drone at 5 m: atan(5 / 6) = 40 deg below the horizon
  return g;
}

namespace {

struct ListSlot {
  std::vector<std::string> path;  // e.g. {"world", "occluders"}
  std::function<Status(const YAML::Node&, const std::string&)> load;
};

template <class P>
std::function<Status(const YAML::Node&, const std::string&)> list_loader(std::vector<P>& out, std::string name,
                                                                         const std::string& source) {
  return [&out, name, source](const YAML::Node& seq, const std::string&) -> Status {
    if (seq.IsNull()) {
      out.clear();
      return ok_status();
    }
    if (!seq.IsSequence()) return make_error(ErrorCode::kInvalidArgument, source + ": key '" + name + "': expected a list");
    std::vector<P> items;
    for (std::size_t i = 0; i < seq.size(); ++i) {
      auto item = load_params<P>(seq[i], source + " (" + name + "[" + std::to_string(i) + "])");
      if (!item) return item.error();
      items.push_back(*item);
    }
    out = std::move(items);
    return ok_status();
  };
}

std::vector<std::pair<std::vector<std::string>, std::function<Status(const YAML::Node&, const std::string&)>>> list_slots(
    Scenario& s, const std::string& source) {
  return {
      {{"world", "occluders"}, list_loader(s.world.occluders, "world.occluders", source)},
      {{"world", "lighting", "keyframes"}, list_loader(s.world.lighting.keyframes, "world.lighting.keyframes", source)},
      {{"target", "random_waypoints", "passes"},
       list_loader(s.target.random_waypoints.passes, "target.random_waypoints.passes", source)},
      {{"target", "scripted"}, list_loader(s.target.scripted, "target.scripted", source)},
  };
}

}  // namespace

Result<Scenario> parse_scenario(const YAML::Node& root, const std::string& source) {
  if (root && !root.IsNull() && !root.IsMap()) return make_error(ErrorCode::kParseError, source + ": expected a map");
  YAML::Node clean = root && !root.IsNull() ? YAML::Clone(root) : YAML::Node(YAML::NodeType::Map);
  // Take the lists out (the struct loader knows only scalars, numeric lists and maps), load the rest, then
  // each list element with the same loader.
  Scenario probe;
  std::vector<std::pair<std::vector<std::string>, YAML::Node>> found;
  for (auto& [path, loader] : list_slots(probe, source)) {
    // reset(), not operator=: assigning a yaml-cpp node overwrites what it refers to.
    YAML::Node parent;
    parent.reset(clean);
    bool ok = true;
    for (std::size_t i = 0; i + 1 < path.size() && ok; ++i) {
      if (!parent.IsMap() || !parent[path[i]] || !parent[path[i]].IsMap()) ok = false;
      else parent.reset(parent[path[i]]);
    }
    if (ok && parent.IsMap() && parent[path.back()]) {
      found.emplace_back(path, YAML::Clone(parent[path.back()]));
      parent.remove(path.back());
    }
  }
  auto loaded = load_params<Scenario>(clean, source);
  if (!loaded) return loaded.error();
  Scenario s = std::move(*loaded);
  auto slots = list_slots(s, source);
  for (const auto& [path, node] : found) {
    for (auto& [slot_path, loader] : slots) {
      if (slot_path != path) continue;
      auto st = loader(node, source);
      if (!st) return st.error();
    }
  }
  return s;
}

Result<Scenario> load_scenario(const std::string& path) {
  auto root = load_yaml_file(path);
  if (!root) return root.error();
  return parse_scenario(*root, path);
}

// yaml-cpp writes doubles with 17 digits (0.65 as 0.65000000000000002); 12 significant digits read back
// to the same parameters for every value a scenario uses.
void shorten_numbers(YAML::Node node) {
  if (node.IsScalar()) {
    const std::string& text = node.Scalar();
    if (text.find_first_of(".eE") == std::string::npos || text.size() < 13) return;
    char* end = nullptr;
    const double v = std::strtod(text.c_str(), &end);
    if (end == nullptr || *end != '\0') return;
    char buf[32];
    std::snprintf(buf, sizeof buf, "%.12g", v);
    node = std::string(buf);
  } else if (node.IsSequence()) {
    for (std::size_t i = 0; i < node.size(); ++i) shorten_numbers(node[i]);
  } else if (node.IsMap()) {
    for (auto it = node.begin(); it != node.end(); ++it) shorten_numbers(it->second);
  }
}

std::string dump_scenario(const Scenario& scenario) {
  YAML::Node root = dump_params(scenario);
  auto seq = [](const auto& items) {
    YAML::Node n(YAML::NodeType::Sequence);
    for (const auto& it : items) n.push_back(dump_params(it));
    return n;
  };
  root["world"]["occluders"] = seq(scenario.world.occluders);
  root["world"]["lighting"]["keyframes"] = seq(scenario.world.lighting.keyframes);
  root["target"]["random_waypoints"]["passes"] = seq(scenario.target.random_waypoints.passes);
  root["target"]["scripted"] = seq(scenario.target.scripted);
  shorten_numbers(root);
  YAML::Emitter out;
  out << root;
  return out.c_str();
}

}  // namespace skytrack::sim
