#pragma once
// What the generator (generator/mavgen.py) knows about each message, as a table the codec reads at run
// time: the parser needs CRC_EXTRA and the payload lengths of every id it accepts, and generic decoding
// (flight logs, the peer tests) needs each field's type, offset and name.

#include <cstdint>
#include <span>

namespace skytrack::mavlink {

enum class FieldType : uint8_t { kChar, kUint8, kInt8, kUint16, kInt16, kUint32, kInt32, kUint64, kInt64, kFloat, kDouble };

// Size of one element of a field of this type, bytes.
constexpr int field_type_size(FieldType t) {
  switch (t) {
    case FieldType::kChar: case FieldType::kUint8: case FieldType::kInt8: return 1;
    case FieldType::kUint16: case FieldType::kInt16: return 2;
    case FieldType::kUint32: case FieldType::kInt32: case FieldType::kFloat: return 4;
    case FieldType::kUint64: case FieldType::kInt64: case FieldType::kDouble: return 8;
  }
  return 1;
}

struct FieldInfo {
  const char* name;        // as in the XML (snake_case)
  FieldType type;
  uint16_t offset;         // in the (untruncated) payload, bytes
  uint16_t array_length;   // 0: a scalar
  bool extension;          // a MAVLink 2 extension field (after <extensions/>)
  const char* units;       // the XML's units attribute ("" when none)
  const char* enum_name;   // the XML's enum attribute ("" when none)
};

struct MessageInfo {
  uint32_t id;
  const char* name;
  uint8_t crc_extra;
  uint16_t min_length;     // payload length of the base fields (MAVLink 1), bytes
  uint16_t max_length;     // with the extension fields, bytes
  const FieldInfo* fields; // wire order
  uint16_t field_count;
};

// One definition file (minimal, standard, common, ardupilotmega, ...): its includes and messages.
struct DefinitionFile {
  const char* name;
  const char* const* includes;                 // null-terminated
  std::span<const MessageInfo> (*messages)();
};

// Every file the generator was given, included files before those that include them.
std::span<const DefinitionFile> definition_files();

}  // namespace skytrack::mavlink
