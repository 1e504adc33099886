// The embedded KCF variants; see kcf_variants.hpp.
#include "skytrack/vision/kcf_variants.hpp"

#include "skytrack/core/check.hpp"

namespace skytrack::vision {

const std::vector<KcfVariant>& kcf_variants() {
  static const std::vector<KcfVariant> variants = [] {
    std::vector<KcfVariant> out;
    for (const std::string_view text : detail::kcf_variant_yaml()) {
      const YAML::Node doc = YAML::Load(std::string(text));
      SKYTRACK_CHECK(doc.IsMap() && doc["name"] && doc["description"] && doc["params"] && doc["params"].IsMap(),
                     "embedded KCF variant: needs name, description and a params map");
      out.push_back(KcfVariant{doc["name"].as<std::string>(), doc["description"].as<std::string>(), doc["params"]});
    }
    return out;
  }();
  return variants;
}

}  // namespace skytrack::vision
