#pragma once
// The KCF variants: named parameter sets, one YAML file each in modules/vision/config/ (name,
// description, params: a KcfParams map over the defaults), embedded into the library at build time so
// that a build from a fresh clone finds them wherever it runs.

#include <yaml-cpp/yaml.h>

#include <string>
#include <string_view>
#include <vector>

namespace skytrack::vision {

struct KcfVariant {
  std::string name;         // the registry name, e.g. kcf-onboard
  std::string description;  // one line for `skytrack trackers`
  YAML::Node params;        // KcfParams keys over the defaults (a map, possibly empty)
};

// Every embedded variant, in the order of the files (parsed once; a malformed file is a build error
// that an invariant check reports).
const std::vector<KcfVariant>& kcf_variants();

namespace detail {
const std::vector<std::string_view>& kcf_variant_yaml();  // the embedded texts (generated)
}  // namespace detail

}  // namespace skytrack::vision
