#!/usr/bin/env python3
"""skytrack's MAVLink 2 code generator (ours; Python 3's standard library only).

Reads the official message definition XML files (third_party/mavlink/*.xml, the protocol's
specification) and writes, for each file F.xml:

  OUT/skytrack/mavlink/gen/F.hpp   enums and message structs (typed fields, units in comments)
  OUT/F.cpp                        pack/unpack of each message and the file's MessageInfo table

and OUT/skytrack_mavlink_files.cpp, the table of all files (name, includes, messages).

Why our own generator: the upstream generator (pymavlink's mavgen) is not packaged by Debian 12 and
its C output is a macro-heavy C API; skytrack wants C++ structs with typed fields, a descriptor table
for generic decoding (flight logs, the peer tests) and nothing fetched at build time.

The serialisation rules implemented here are those of the MAVLink 2 serialisation guide
(mavlink.io/en/guide/serialization.html):
  - base fields are sent sorted by the size of their element type, largest first, stable among equal
    sizes; extension fields (after <extensions/>) follow in XML order, unsorted;
  - CRC_EXTRA is the X.25 CRC of "NAME " followed, for each base field in wire order, by
    "TYPE NAME " and, for arrays, one byte holding the array length; then low byte XOR high byte;
  - uint8_t_mavlink_version is a uint8_t on the wire and in the CRC.

Usage: mavgen.py --out DIR F1.xml [F2.xml ...]   (included files must be among the inputs)
"""

import argparse
import keyword
import os
import re
import sys
import xml.etree.ElementTree as ET

TYPES = {
    # xml type: (C++ type, size, FieldType enumerator)
    "char": ("char", 1, "kChar"),
    "uint8_t": ("uint8_t", 1, "kUint8"),
    "int8_t": ("int8_t", 1, "kInt8"),
    "uint16_t": ("uint16_t", 2, "kUint16"),
    "int16_t": ("int16_t", 2, "kInt16"),
    "uint32_t": ("uint32_t", 4, "kUint32"),
    "int32_t": ("int32_t", 4, "kInt32"),
    "uint64_t": ("uint64_t", 8, "kUint64"),
    "int64_t": ("int64_t", 8, "kInt64"),
    "float": ("float", 4, "kFloat"),
    "double": ("double", 8, "kDouble"),
}

CPP_KEYWORDS = {
    "alignas", "alignof", "and", "asm", "auto", "bool", "break", "case", "catch", "char", "class", "const",
    "constexpr", "continue", "default", "delete", "do", "double", "else", "enum", "explicit", "export",
    "extern", "false", "float", "for", "friend", "goto", "if", "inline", "int", "long", "mutable",
    "namespace", "new", "noexcept", "not", "nullptr", "operator", "or", "private", "protected", "public",
    "register", "return", "short", "signed", "sizeof", "static", "struct", "switch", "template", "this",
    "throw", "true", "try", "typedef", "typename", "union", "unsigned", "using", "virtual", "void",
    "volatile", "while", "xor",
}


def x25(data, crc=0xFFFF):
    """CRC-16/MCRF4XX as MAVLink accumulates it (checksum.h's crc_accumulate)."""
    for b in data:
        tmp = b ^ (crc & 0xFF)
        tmp = (tmp ^ (tmp << 4)) & 0xFF
        crc = ((crc >> 8) ^ (tmp << 8) ^ (tmp << 3) ^ (tmp >> 4)) & 0xFFFF
    return crc


class Field:
    def __init__(self, el, extension):
        self.name = el.get("name")
        raw = el.get("type")
        m = re.fullmatch(r"([a-z0-9_]+)\[(\d+)\]", raw)
        self.array_length = int(m.group(2)) if m else 0
        base = m.group(1) if m else raw
        self.wire_type = "uint8_t" if base == "uint8_t_mavlink_version" else base
        if self.wire_type not in TYPES:
            raise ValueError(f"field {self.name}: unknown type {raw}")
        self.cpp_type, self.size, self.kind = TYPES[self.wire_type]
        self.extension = extension
        self.units = el.get("units") or ""
        self.enum = el.get("enum") or ""
        self.description = " ".join((el.text or "").split())
        self.offset = 0
        self.cpp_name = self.name + "_" if (self.name in CPP_KEYWORDS or keyword.iskeyword(self.name)) else self.name

    @property
    def length(self):
        return self.size * max(1, self.array_length)


class Message:
    def __init__(self, el, file):
        self.id = int(el.get("id"))
        self.name = el.get("name")
        self.file = file
        self.description = " ".join((el.findtext("description") or "").split())
        fields, extension = [], False
        for child in el:
            if child.tag == "extensions":
                extension = True
            elif child.tag == "field":
                fields.append(Field(child, extension))
        base = [f for f in fields if not f.extension]
        ext = [f for f in fields if f.extension]
        self.xml_fields = fields
        self.wire_fields = sorted(base, key=lambda f: -f.size) + ext  # sorted() is stable
        offset = 0
        for f in self.wire_fields:
            f.offset = offset
            offset += f.length
        self.max_length = offset
        self.min_length = sum(f.length for f in base)
        crc = x25((self.name + " ").encode())
        for f in self.wire_fields:
            if f.extension:
                continue
            crc = x25((f.wire_type + " ").encode(), crc)
            crc = x25((f.name + " ").encode(), crc)
            if f.array_length:
                crc = x25(bytes([f.array_length]), crc)
        self.crc_extra = (crc & 0xFF) ^ (crc >> 8)
        self.struct = "".join(p.capitalize() for p in self.name.split("_"))
        if self.struct[0].isdigit():
            self.struct = "M" + self.struct


class Enum:
    def __init__(self, el, file):
        self.name = el.get("name")
        self.file = file
        self.bitmask = el.get("bitmask") == "true"
        self.description = " ".join((el.findtext("description") or "").split())
        self.entries = []
        for e in el.findall("entry"):
            value = e.get("value")
            self.entries.append((e.get("name"), int(value, 0) if value is not None else None,
                                 " ".join((e.findtext("description") or "").split())))


def comment(text, width=110, prefix="// "):
    words, lines, line = text.split(), [], ""
    for w in words:
        if len(line) + len(w) + 1 > width:
            lines.append(line)
            line = w
        else:
            line = (line + " " + w).strip()
    if line:
        lines.append(line)
    return "\n".join(prefix + l for l in lines)


def cpp_escape(s):
    return s.replace("\\", "\\\\").replace('"', '\\"')


def load(path):
    root = ET.parse(path).getroot()
    name = os.path.splitext(os.path.basename(path))[0]
    includes = [os.path.splitext(i.text.strip())[0] for i in root.findall("include")]
    messages = [Message(m, name) for m in root.iter("message")]
    enums = [Enum(e, name) for e in root.iter("enum")]
    return name, includes, messages, enums


def field_decl(f):
    t = f"std::array<{f.cpp_type}, {f.array_length}>" if f.array_length else f.cpp_type
    init = "{}" if f.array_length else " = 0"
    note = []
    if f.units:
        note.append(f"[{f.units}]")
    if f.enum:
        note.append(f"({f.enum})")
    if f.extension:
        note.append("(extension)")
    note.append(f.description)
    return f"  {t} {f.cpp_name}{init};  // " + " ".join(note)


def write_if_changed(path, text):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if os.path.exists(path):
        with open(path, encoding="utf-8") as fh:
            if fh.read() == text:
                return
    with open(path, "w", encoding="utf-8") as fh:
        fh.write(text)


def generate(files, out):
    defined_enums = {}
    all_ids = {}
    for name, includes, messages, enums in files:
        for m in messages:
            if m.id in all_ids:
                raise ValueError(f"{name}.xml: message id {m.id} ({m.name}) already used by {all_ids[m.id]}")
            all_ids[m.id] = f"{m.name} in {m.file}.xml"
        h = [f"#pragma once\n// Generated by modules/mavlink/generator/mavgen.py from third_party/mavlink/{name}.xml: do not edit.",
             "#include <array>\n#include <cstdint>\n#include <span>\n"]
        h += [f'#include "skytrack/mavlink/gen/{i}.hpp"' for i in includes]
        h.append('#include "skytrack/mavlink/message_info.hpp"\n')
        h.append("namespace skytrack::mavlink {\n")
        for e in enums:
            # An enum that an including file extends (ardupilotmega adds MAV_CMDs) gets a second enum named
            # NAME_<file>: C++ enums cannot be reopened. Fields are plain integers, so both convert.
            cname = e.name if e.name not in defined_enums else f"{e.name}_{name}"
            defined_enums.setdefault(e.name, name)
            h.append(comment(f"{e.name}{' (bitmask)' if e.bitmask else ''}: {e.description}"))
            h.append(f"enum {cname} : uint32_t {{")
            for en, value, desc in e.entries:
                v = f" = {value}" if value is not None else ""
                h.append(f"  {en}{v},{('  // ' + desc[:150]) if desc else ''}")
            h.append("};\n")
        for m in messages:
            h.append(comment(f"{m.name} (#{m.id}): {m.description}"))
            h.append(f"struct {m.struct} {{")
            h.append(f"  static constexpr uint32_t kId = {m.id};")
            h.append(f'  static constexpr const char* kName = "{m.name}";')
            h.append(f"  static constexpr uint8_t kCrcExtra = {m.crc_extra};")
            h.append(f"  static constexpr uint16_t kMinLength = {m.min_length};  // base fields, bytes")
            h.append(f"  static constexpr uint16_t kMaxLength = {m.max_length};  // with extensions, bytes")
            for f in m.xml_fields:
                h.append(field_decl(f))
            h.append("  // The whole payload (kMaxLength bytes, wire order, little-endian) into out.")
            h.append("  void pack(std::span<uint8_t, kMaxLength> out) const;")
            h.append("  // A payload of any length: bytes past its end read as zero (MAVLink 2 truncation).")
            h.append(f"  static {m.struct} unpack(std::span<const uint8_t> payload);")
            h.append("  bool operator==(const " + m.struct + "&) const = default;")
            h.append("};\n")
        h.append(f"// This file's messages, in id order.\nstd::span<const MessageInfo> messages_{name}();\n")
        h.append("}  // namespace skytrack::mavlink\n")
        write_if_changed(os.path.join(out, "skytrack", "mavlink", "gen", f"{name}.hpp"), "\n".join(h))

        c = [f"// Generated by modules/mavlink/generator/mavgen.py from third_party/mavlink/{name}.xml: do not edit.",
             f'#include "skytrack/mavlink/gen/{name}.hpp"\n#include "skytrack/mavlink/wire.hpp"\n',
             "namespace skytrack::mavlink {\n"]
        for m in messages:
            c.append(f"void {m.struct}::pack(std::span<uint8_t, kMaxLength> out) const {{")
            if not m.wire_fields:
                c.append("  (void)out;")
            for f in m.wire_fields:
                c.append(f"  wire::put(out.data() + {f.offset}, {f.cpp_name});")
            c.append("}\n")
            c.append(f"{m.struct} {m.struct}::unpack(std::span<const uint8_t> payload) {{")
            c.append(f"  {m.struct} m;")
            c.append("  std::array<uint8_t, kMaxLength == 0 ? 1 : kMaxLength> full{};")
            c.append("  wire::copy_prefix(payload, full);")
            for f in m.wire_fields:
                c.append(f"  wire::get(full.data() + {f.offset}, m.{f.cpp_name});")
            c.append("  return m;\n}\n")
        c.append("namespace {")
        for m in messages:
            if not m.wire_fields:
                continue
            c.append(f"constexpr FieldInfo kFields{m.struct}[] = {{")
            for f in m.wire_fields:
                c.append(f'    {{"{f.name}", FieldType::{f.kind}, {f.offset}, {f.array_length}, '
                         f'{"true" if f.extension else "false"}, "{cpp_escape(f.units)}", "{f.enum}"}},')
            c.append("};")
        c.append(f"constexpr MessageInfo kMessages[] = {{")
        for m in sorted(messages, key=lambda m: m.id):
            fields = f"kFields{m.struct}" if m.wire_fields else "nullptr"
            c.append(f'    {{{m.id}, "{m.name}", {m.crc_extra}, {m.min_length}, {m.max_length}, {fields}, '
                     f"{len(m.wire_fields)}}},")
        if not messages:
            c.append("    {0, nullptr, 0, 0, 0, nullptr, 0},")
        c.append("};\n}  // namespace\n")
        count = len(messages)
        c.append(f"std::span<const MessageInfo> messages_{name}() {{ return {{kMessages, {count}}}; }}\n")
        c.append("}  // namespace skytrack::mavlink")
        write_if_changed(os.path.join(out, f"{name}.cpp"), "\n".join(c) + "\n")

    t = ["// Generated by modules/mavlink/generator/mavgen.py: do not edit.",
         '#include "skytrack/mavlink/message_info.hpp"']
    t += [f'#include "skytrack/mavlink/gen/{name}.hpp"' for name, *_ in files]
    t.append("\nnamespace skytrack::mavlink {\n\nnamespace {")
    for name, includes, *_ in files:
        inc = ", ".join(f'"{i}"' for i in includes)
        t.append(f"constexpr const char* kIncludes_{name}[] = {{{inc}{', ' if inc else ''}nullptr}};")
    t.append("constexpr DefinitionFile kFiles[] = {")
    for name, *_ in files:
        t.append(f'    {{"{name}", kIncludes_{name}, &messages_{name}}},')
    t.append("};\n}  // namespace\n")
    t.append(f"std::span<const DefinitionFile> definition_files() {{ return {{kFiles, {len(files)}}}; }}\n")
    t.append("}  // namespace skytrack::mavlink")
    write_if_changed(os.path.join(out, "skytrack_mavlink_files.cpp"), "\n".join(t) + "\n")


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", required=True)
    ap.add_argument("xml", nargs="+")
    args = ap.parse_args()
    try:
        files = [load(p) for p in args.xml]
        names = {f[0] for f in files}
        for name, includes, *_ in files:
            missing = [i for i in includes if i not in names]
            if missing:
                raise ValueError(f"{name}.xml includes {', '.join(missing)}, which is not among the inputs")
        # Included files first, so that the first definition of an enum is the included one.
        ordered, seen = [], set()
        by_name = {f[0]: f for f in files}

        def visit(n, stack=()):
            if n in seen:
                return
            if n in stack:
                raise ValueError(f"include cycle through {n}.xml")
            for i in by_name[n][1]:
                visit(i, stack + (n,))
            seen.add(n)
            ordered.append(by_name[n])

        for f in files:
            visit(f[0])
        generate(ordered, args.out)
    except (ValueError, ET.ParseError, OSError) as e:
        print(f"mavgen: {e}", file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
