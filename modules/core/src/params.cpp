#include "skytrack/core/params.hpp"

#include <filesystem>

namespace skytrack {

Result<YAML::Node> load_yaml_file(const std::string& path) {
  if (!std::filesystem::exists(path)) return make_error(ErrorCode::kNotFound, path + ": no such file");
  try {
    return YAML::LoadFile(path);
  } catch (const YAML::ParserException& e) {
    return make_error(ErrorCode::kParseError, path + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  } catch (const YAML::Exception& e) {
    return make_error(ErrorCode::kIoError, path + ": " + e.what());
  }
}

}  // namespace skytrack
