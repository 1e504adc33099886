#include "skytrack/mavlink/fields_json.hpp"

#include <cmath>
#include <cstring>
#include <string>
#include <vector>

#include "skytrack/mavlink/wire.hpp"

namespace skytrack::mavlink {

namespace {

template <class T>
nlohmann::ordered_json number_at(const uint8_t* p) {
  T v{};
  wire::get(p, v);
  if constexpr (std::is_floating_point_v<T>) {
    if (!std::isfinite(v)) return nullptr;
    return static_cast<double>(v);
  } else {
    return v;
  }
}

nlohmann::ordered_json element(FieldType t, const uint8_t* p) {
  switch (t) {
    case FieldType::kChar: return number_at<int8_t>(p);
    case FieldType::kUint8: return number_at<uint8_t>(p);
    case FieldType::kInt8: return number_at<int8_t>(p);
    case FieldType::kUint16: return number_at<uint16_t>(p);
    case FieldType::kInt16: return number_at<int16_t>(p);
    case FieldType::kUint32: return number_at<uint32_t>(p);
    case FieldType::kInt32: return number_at<int32_t>(p);
    case FieldType::kUint64: return number_at<uint64_t>(p);
    case FieldType::kInt64: return number_at<int64_t>(p);
    case FieldType::kFloat: return number_at<float>(p);
    case FieldType::kDouble: return number_at<double>(p);
  }
  return nullptr;
}

}  // namespace

nlohmann::ordered_json fields_json(const MessageInfo& info, std::span<const uint8_t> payload) {
  std::vector<uint8_t> full(info.max_length, 0);
  std::memcpy(full.data(), payload.data(), std::min<std::size_t>(payload.size(), full.size()));
  nlohmann::ordered_json j = nlohmann::ordered_json::object();
  for (uint16_t k = 0; k < info.field_count; ++k) {
    const FieldInfo& f = info.fields[k];
    const uint8_t* p = full.data() + f.offset;
    if (f.array_length == 0) {
      j[f.name] = element(f.type, p);
    } else if (f.type == FieldType::kChar) {
      const auto* c = reinterpret_cast<const char*>(p);
      j[f.name] = std::string(c, strnlen(c, f.array_length));
    } else {
      nlohmann::ordered_json a = nlohmann::ordered_json::array();
      const int size = field_type_size(f.type);
      for (uint16_t e = 0; e < f.array_length; ++e) a.push_back(element(f.type, p + e * size));
      j[f.name] = std::move(a);
    }
  }
  return j;
}

}  // namespace skytrack::mavlink
