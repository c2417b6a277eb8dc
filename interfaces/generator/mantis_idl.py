#!/usr/bin/env python3
"""Mantis interface generator: ROS 2 .msg/.srv files -> C++ structs, XCDR1 codec, type metadata.

Standard library only. Invoked by CMake (see cmake/mantis_generate_interfaces.cmake):

    mantis_idl.py --root DIR --out DIR [--list-outputs]

DIR holds one folder per ROS package namespace (``sensor_msgs/msg/Image.msg``,
``composition_interfaces/srv/LoadNode.srv``). For every type it emits
``include/<pkg>/<msg|srv>/<snake_name>.hpp`` (struct, constants, TypeSupport declaration) and
per package ``src/<pkg>.cpp`` (serialised size, CDR writer/reader, conversion to a dynamic
tree, TypeInfo with the ros2msg schema text, registry entry).
"""

from __future__ import annotations

import argparse
import hashlib
import json
import os
import re
import sys
from dataclasses import dataclass, field
from typing import Dict, List, Optional, Tuple

PRIMITIVES = {
    # ros type: (C++ type, size, TypeId enumerator)
    'bool': ('bool', 1, 'kBool'),
    'byte': ('uint8_t', 1, 'kByte'),
    'char': ('uint8_t', 1, 'kChar'),
    'float32': ('float', 4, 'kFloat32'),
    'float64': ('double', 8, 'kFloat64'),
    'int8': ('int8_t', 1, 'kInt8'),
    'uint8': ('uint8_t', 1, 'kUInt8'),
    'int16': ('int16_t', 2, 'kInt16'),
    'uint16': ('uint16_t', 2, 'kUInt16'),
    'int32': ('int32_t', 4, 'kInt32'),
    'uint32': ('uint32_t', 4, 'kUInt32'),
    'int64': ('int64_t', 8, 'kInt64'),
    'uint64': ('uint64_t', 8, 'kUInt64'),
}
INTEGER_TYPES = {'byte', 'char', 'int8', 'uint8', 'int16', 'uint16', 'int32', 'uint32',
                 'int64', 'uint64'}
INTEGER_RANGES = {
    'byte': (0, 255), 'char': (0, 255), 'int8': (-128, 127), 'uint8': (0, 255),
    'int16': (-2**15, 2**15 - 1), 'uint16': (0, 2**16 - 1),
    'int32': (-2**31, 2**31 - 1), 'uint32': (0, 2**32 - 1),
    'int64': (-2**63, 2**63 - 1), 'uint64': (0, 2**64 - 1),
}
CPP_KEYWORDS = {'class', 'delete', 'new', 'default', 'operator', 'template', 'typename',
                'namespace', 'register', 'union', 'int', 'char', 'bool', 'float', 'double',
                'signed', 'unsigned', 'private', 'public', 'protected', 'this', 'virtual'}
EMPTY_MEMBER = 'structure_needs_at_least_one_member'
DELIMITER = '=' * 80


class IdlError(Exception):
    """A definition file is malformed; the message names file and line."""


def snake_case(name: str) -> str:
    """rosidl's CamelCase -> snake_case (PointCloud2 -> point_cloud2, TFMessage -> tf_message)."""
    value = re.sub(r'(.)([A-Z][a-z]+)', r'\1_\2', name)
    value = re.sub(r'([a-z0-9])([A-Z])', r'\1_\2', value)
    return value.lower()


@dataclass
class FieldType:
    base: str                     # primitive name, 'string', 'wstring' or 'pkg/Type'
    string_bound: int = 0         # for string<=N
    array: str = 'none'           # none | fixed | sequence | bounded
    array_size: int = 0           # fixed size or upper bound

    @property
    def is_primitive(self) -> bool:
        return self.base in PRIMITIVES

    @property
    def is_string(self) -> bool:
        return self.base in ('string', 'wstring')

    @property
    def is_nested(self) -> bool:
        return not self.is_primitive and not self.is_string


@dataclass
class Field:
    name: str
    type: FieldType
    default: Optional[str] = None   # raw literal text
    line: int = 0


@dataclass
class Constant:
    name: str
    type: FieldType
    value: str
    line: int = 0


@dataclass
class Message:
    package: str
    kind: str                      # 'msg' or 'srv'
    name: str                      # Image, LoadNode_Request
    text: str                      # the definition text (for the schema)
    path: str
    fields: List[Field] = field(default_factory=list)
    constants: List[Constant] = field(default_factory=list)

    @property
    def ros_name(self) -> str:
        return f'{self.package}/{self.kind}/{self.name}'

    @property
    def short_name(self) -> str:   # as rosbag2 refers to dependencies: pkg/Type
        return f'{self.package}/{self.name}'

    @property
    def dds_name(self) -> str:
        return f'{self.package}::{self.kind}::dds_::{self.name}_'

    @property
    def cpp_name(self) -> str:
        return f'::{self.package}::{self.kind}::{self.name}'

    @property
    def ident(self) -> str:        # a C identifier unique to the type
        return f'{self.package}__{self.kind}__{self.name}'


@dataclass
class Service:
    package: str
    name: str
    path: str
    text: str
    request: Message
    response: Message

    @property
    def ros_name(self) -> str:
        return f'{self.package}/srv/{self.name}'


def strip_comment(line: str) -> str:
    quote = None
    for i, ch in enumerate(line):
        if quote:
            if ch == quote:
                quote = None
        elif ch in '"\'':
            quote = ch
        elif ch == '#':
            return line[:i]
    return line


TYPE_RE = re.compile(
    r'^(?P<base>[A-Za-z][A-Za-z0-9_]*(/[A-Za-z][A-Za-z0-9_]*)?)'
    r'(<=(?P<sbound>[0-9]+))?'
    r'(\[(?P<arr>(<=)?[0-9]*)\])?$')
NAME_RE = re.compile(r'^[a-z][a-z0-9_]*$')
CONST_NAME_RE = re.compile(r'^[A-Z][A-Z0-9_]*$')


def parse_type(text: str, package: str, where: str) -> FieldType:
    m = TYPE_RE.match(text)
    if not m:
        raise IdlError(f'{where}: cannot parse type "{text}"')
    base = m.group('base')
    ft = FieldType(base=base)
    if m.group('sbound'):
        if base not in ('string', 'wstring'):
            raise IdlError(f'{where}: only strings take a <=N bound, not "{base}"')
        ft.string_bound = int(m.group('sbound'))
    if base not in PRIMITIVES and base not in ('string', 'wstring'):
        if '/' not in base:
            if base == 'Header':
                raise IdlError(f'{where}: write std_msgs/Header in ROS 2 definitions')
            base = f'{package}/{base}'
        parts = base.split('/')
        if len(parts) != 2:
            raise IdlError(f'{where}: bad nested type "{text}"')
        ft.base = base
    if base == 'wstring':
        raise IdlError(f'{where}: wstring is not supported by the Mantis codec')
    arr = m.group('arr')
    if arr is not None:
        if arr == '':
            ft.array = 'sequence'
        elif arr.startswith('<='):
            ft.array = 'bounded'
            ft.array_size = int(arr[2:])
        else:
            ft.array = 'fixed'
            ft.array_size = int(arr)
            if ft.array_size == 0:
                raise IdlError(f'{where}: fixed array of size 0')
    return ft


def parse_definition(text: str, package: str, kind: str, name: str, path: str,
                     first_line: int = 1) -> Message:
    msg = Message(package=package, kind=kind, name=name, text=text, path=path)
    seen = set()
    for offset, raw in enumerate(text.split('\n')):
        lineno = first_line + offset
        where = f'{path}:{lineno}'
        line = raw.strip()
        if not line or line.startswith('#'):
            continue
        # Constants: TYPE NAME=VALUE (string constants keep everything after '=').
        m = re.match(r'^(\S+)\s+([A-Za-z][A-Za-z0-9_]*)\s*=\s*(.*)$', line)
        if m and not m.group(1).endswith(']'):
            ctype = parse_type(m.group(1), package, where)
            if ctype.array != 'none' or ctype.is_nested:
                raise IdlError(f'{where}: constants must be primitive or string')
            value = m.group(3)
            if ctype.is_string:
                value = value.strip()
            else:
                value = strip_comment(value).strip()
            if not CONST_NAME_RE.match(m.group(2)):
                raise IdlError(f'{where}: constant name "{m.group(2)}" must be UPPER_CASE')
            msg.constants.append(Constant(m.group(2), ctype, value, lineno))
            continue
        line = strip_comment(line).strip()
        if not line:
            continue
        parts = line.split(None, 2)
        if len(parts) < 2:
            raise IdlError(f'{where}: expected "TYPE NAME [DEFAULT]", got "{line}"')
        ftype = parse_type(parts[0], package, where)
        fname = parts[1]
        if not NAME_RE.match(fname) or '__' in fname or fname.endswith('_'):
            raise IdlError(f'{where}: invalid field name "{fname}"')
        if fname in seen:
            raise IdlError(f'{where}: duplicate field "{fname}"')
        seen.add(fname)
        default = parts[2].strip() if len(parts) == 3 else None
        if default is not None and ftype.is_nested:
            raise IdlError(f'{where}: nested field "{fname}" cannot have a default')
        msg.fields.append(Field(fname, ftype, default, lineno))
    return msg


def load_all(root: str) -> Tuple[Dict[str, Message], List[Service], List[str]]:
    messages: Dict[str, Message] = {}
    services: List[Service] = []
    packages: List[str] = []
    for pkg in sorted(os.listdir(root)):
        pdir = os.path.join(root, pkg)
        if not os.path.isdir(pdir) or not re.match(r'^[a-z][a-z0-9_]*$', pkg):
            continue
        has = False
        mdir = os.path.join(pdir, 'msg')
        if os.path.isdir(mdir):
            for fn in sorted(os.listdir(mdir)):
                if not fn.endswith('.msg'):
                    continue
                has = True
                path = os.path.join(mdir, fn)
                with open(path, encoding='utf-8') as f:
                    text = f.read()
                m = parse_definition(text, pkg, 'msg', fn[:-4], path)
                messages[m.ros_name] = m
        sdir = os.path.join(pdir, 'srv')
        if os.path.isdir(sdir):
            for fn in sorted(os.listdir(sdir)):
                if not fn.endswith('.srv'):
                    continue
                has = True
                path = os.path.join(sdir, fn)
                with open(path, encoding='utf-8') as f:
                    text = f.read()
                lines = text.split('\n')
                seps = [i for i, l in enumerate(lines) if l.strip() == '---']
                if len(seps) != 1:
                    raise IdlError(f'{path}: a service needs exactly one "---" line')
                req_text = '\n'.join(lines[:seps[0]])
                resp_text = '\n'.join(lines[seps[0] + 1:])
                name = fn[:-4]
                req = parse_definition(req_text, pkg, 'srv', name + '_Request', path, 1)
                resp = parse_definition(resp_text, pkg, 'srv', name + '_Response', path,
                                        seps[0] + 2)
                messages[req.ros_name] = req
                messages[resp.ros_name] = resp
                services.append(Service(pkg, name, path, text, req, resp))
        if has:
            packages.append(pkg)
    # Resolve nested references.
    for m in messages.values():
        for f in m.fields:
            if f.type.is_nested:
                ref = msg_ref(f.type.base)
                if ref not in messages:
                    raise IdlError(f'{m.path}:{f.line}: unknown type "{f.type.base}"')
    return messages, services, packages


def msg_ref(base: str) -> str:
    pkg, name = base.split('/')
    return f'{pkg}/msg/{name}'


# ---------------------------------------------------------------------------- literal parsing

def parse_literal(value: str, ftype: FieldType, where: str, is_array_elem=False):
    """Returns a C++ literal for a default/constant value of a primitive or string type."""
    base = ftype.base
    if ftype.array != 'none' and not is_array_elem:
        v = value.strip()
        if not (v.startswith('[') and v.endswith(']')):
            raise IdlError(f'{where}: array default must be [a, b, ...]')
        inner = v[1:-1].strip()
        items = split_array_literal(inner) if inner else []
        if ftype.array == 'fixed' and len(items) != ftype.array_size:
            raise IdlError(f'{where}: array default has {len(items)} items, expected '
                           f'{ftype.array_size}')
        if ftype.array == 'bounded' and len(items) > ftype.array_size:
            raise IdlError(f'{where}: array default exceeds bound {ftype.array_size}')
        return [parse_literal(i, ftype, where, True) for i in items]
    if base == 'bool':
        v = value.strip().lower()
        if v in ('true', '1'):
            return 'true'
        if v in ('false', '0'):
            return 'false'
        raise IdlError(f'{where}: bad bool literal "{value}"')
    if base in INTEGER_TYPES:
        try:
            n = int(value.strip(), 0)
        except ValueError:
            raise IdlError(f'{where}: bad integer literal "{value}"') from None
        lo, hi = INTEGER_RANGES[base]
        if not lo <= n <= hi:
            raise IdlError(f'{where}: {n} out of range for {base}')
        if base == 'int64' and n == lo:
            return '(-9223372036854775807LL - 1)'
        suffix = {'int64': 'LL', 'uint64': 'ULL', 'uint32': 'U'}.get(base, '')
        return f'{n}{suffix}'
    if base in ('float32', 'float64'):
        try:
            x = float(value.strip())
        except ValueError:
            raise IdlError(f'{where}: bad float literal "{value}"') from None
        text = repr(x)
        if 'inf' in text or 'nan' in text:
            raise IdlError(f'{where}: non-finite float literal')
        if '.' not in text and 'e' not in text:
            text += '.0'
        return text + ('f' if base == 'float32' else '')
    if base == 'string':
        v = value.strip()
        if len(v) >= 2 and v[0] == v[-1] and v[0] in '"\'':
            v = v[1:-1]
        if ftype.string_bound and len(v.encode()) > ftype.string_bound:
            raise IdlError(f'{where}: string default longer than bound {ftype.string_bound}')
        return cpp_string(v)
    raise IdlError(f'{where}: no literal for type {base}')


def split_array_literal(inner: str) -> List[str]:
    items, cur, quote = [], '', None
    for ch in inner:
        if quote:
            cur += ch
            if ch == quote:
                quote = None
        elif ch in '"\'':
            quote = ch
            cur += ch
        elif ch == ',':
            items.append(cur.strip())
            cur = ''
        else:
            cur += ch
    if cur.strip():
        items.append(cur.strip())
    return items


def cpp_string(s: str) -> str:
    out = '"'
    for b in s.encode('utf-8'):
        c = chr(b)
        if c == '"':
            out += '\\"'
        elif c == '\\':
            out += '\\\\'
        elif 32 <= b < 127:
            out += c
        else:
            out += f'\\{b:03o}'
    return out + '"'


# ---------------------------------------------------------------------------- C++ emission

def cpp_elem_type(ft: FieldType) -> str:
    if ft.is_primitive:
        return PRIMITIVES[ft.base][0]
    if ft.base == 'string':
        return 'std::string'
    pkg, name = ft.base.split('/')
    return f'::{pkg}::msg::{name}'


def cpp_field_type(ft: FieldType) -> str:
    e = cpp_elem_type(ft)
    if ft.array == 'fixed':
        return f'std::array<{e}, {ft.array_size}>'
    if ft.array in ('sequence', 'bounded'):
        return f'std::vector<{e}>'
    return e


def member_name(name: str) -> str:
    return name + '_' if name in CPP_KEYWORDS else name


def effective_fields(m: Message) -> List[Field]:
    if m.fields:
        return m.fields
    return [Field(EMPTY_MEMBER, FieldType('uint8'), None, 0)]


def header_path(m: Message) -> str:
    if m.kind == 'msg':
        return f'{m.package}/msg/{snake_case(m.name)}.hpp'
    base = m.name.rsplit('_', 1)[0]
    return f'{m.package}/srv/{snake_case(base)}.hpp'


def is_fixed_size(m: Message, messages: Dict[str, Message], memo: Dict[str, bool]) -> bool:
    if m.ros_name in memo:
        return memo[m.ros_name]
    result = True
    for f in effective_fields(m):
        if f.type.array in ('sequence', 'bounded') or f.type.is_string:
            result = False
        elif f.type.is_nested and not is_fixed_size(messages[msg_ref(f.type.base)], messages, memo):
            result = False
    memo[m.ros_name] = result
    return result


def dependencies(m: Message, messages: Dict[str, Message]) -> List[Message]:
    """Every nested type reachable from m, depth-first in order of first use."""
    out: List[Message] = []
    seen = set()

    def visit(msg: Message):
        for f in msg.fields:
            if f.type.is_nested:
                ref = msg_ref(f.type.base)
                if ref not in seen:
                    seen.add(ref)
                    dep = messages[ref]
                    out.append(dep)
                    visit(dep)
    visit(m)
    return out


def schema_text(m: Message, messages: Dict[str, Message]) -> str:
    parts = [m.text.rstrip('\n')]
    for dep in dependencies(m, messages):
        parts.append(f'{DELIMITER}\nMSG: {dep.short_name}\n{dep.text.rstrip(chr(10))}')
    return '\n'.join(parts) + '\n'


def emit_struct(m: Message, out: List[str]):
    where = m.path
    out.append(f'/// {m.ros_name} (generated from {os.path.basename(m.path)}).')
    out.append(f'struct {m.name}')
    out.append('{')
    for c in m.constants:
        lit = parse_literal(c.value, c.type, f'{where}:{c.line}')
        if c.type.is_string:
            out.append(f'  static constexpr const char * {c.name} = {lit};')
        else:
            out.append(f'  static constexpr {PRIMITIVES[c.type.base][0]} {c.name} = {lit};')
    for f in effective_fields(m):
        t = cpp_field_type(f.type)
        init = '{}'
        if f.default is not None:
            lit = parse_literal(f.default, f.type, f'{where}:{f.line}')
            if isinstance(lit, list):
                init = '{' + ', '.join(lit) + '}'
                if f.type.array == 'fixed':
                    init = '{{' + ', '.join(lit) + '}}'
            else:
                init = '{' + lit + '}'
        out.append(f'  {t} {member_name(f.name)}{init};')
    out.append('')
    out.append(f'  bool operator==(const {m.name} &) const = default;')
    out.append('};')
    out.append('')


def emit_header(group: List[Message], service: Optional[Service],
                messages: Dict[str, Message]) -> str:
    m0 = group[0]
    guard = header_path(m0).upper().replace('/', '__').replace('.', '_') + '_'
    out = [f'// Generated by mantis_idl.py from {os.path.basename(m0.path)}. Do not edit.',
           f'#ifndef {guard}', f'#define {guard}', '',
           '#include <array>', '#include <cstdint>', '#include <string>', '#include <vector>', '',
           '#include "mantis_interfaces/type_support.hpp"']
    includes = set()
    for m in group:
        for f in m.fields:
            if f.type.is_nested:
                dep = messages[msg_ref(f.type.base)]
                includes.add(header_path(dep))
    for inc in sorted(includes):
        out.append(f'#include "{inc}"')
    out.append('')
    out.append(f'namespace {m0.package}::{m0.kind}')
    out.append('{')
    out.append('')
    for m in group:
        emit_struct(m, out)
    if service is not None:
        out.append(f'/// {service.ros_name}: request and response types.')
        out.append(f'struct {service.name}')
        out.append('{')
        out.append(f'  using Request = {service.name}_Request;')
        out.append(f'  using Response = {service.name}_Response;')
        out.append(f'  static constexpr const char * kRosName = "{service.ros_name}";')
        out.append('};')
        out.append('')
    out.append(f'}}  // namespace {m0.package}::{m0.kind}')
    out.append('')
    out.append('namespace mantis_interfaces')
    out.append('{')
    for m in group:
        out.append('template<>')
        out.append(f'struct TypeSupport<{m.cpp_name}>')
        out.append('{')
        out.append('  static const TypeInfo & info();')
        out.append(f'  static std::size_t size(const {m.cpp_name} & msg, std::size_t offset);')
        out.append(f'  static void write(CdrWriter & w, const {m.cpp_name} & msg);')
        out.append(f'  static bool read(CdrReader & r, {m.cpp_name} & msg);')
        out.append(f'  static void to_dynamic(const {m.cpp_name} & msg, DynamicValue & out);')
        out.append('};')
    if service is not None:
        out.append('template<>')
        out.append(f'struct ServiceSupport<::{service.package}::srv::{service.name}>')
        out.append('{')
        out.append('  static const ServiceInfo & info();')
        out.append('};')
    out.append('}  // namespace mantis_interfaces')
    out.append('')
    out.append(f'#endif  // {guard}')
    out.append('')
    return '\n'.join(out)


def cpp_raw_string(s: str) -> str:
    # Emit as a sequence of ordinary literals (raw strings could clash with content).
    chunks = []
    for line in s.split('\n'):
        chunks.append(cpp_string(line + '\n'))
    if chunks:
        chunks[-1] = cpp_string(s.split('\n')[-1])
    return '\n    '.join(chunks)


def emit_field_size(f: Field, expr: str, out: List[str], ind: str):
    ft = f.type
    if ft.array == 'none':
        out.append(f'{ind}off = {elem_size_expr(ft, expr)};')
        return
    if ft.array in ('sequence', 'bounded'):
        out.append(f'{ind}off = align(off, 4) + 4;')
    if ft.is_primitive:
        size = PRIMITIVES[ft.base][1]
        count = f'{expr}.size()'
        if ft.array == 'fixed':
            out.append(f'{ind}off = align(off, {size}) + {size * ft.array_size};')
        else:
            out.append(f'{ind}if (!{expr}.empty()) {{ off = align(off, {size}) + {size} * {count}; }}')
        return
    out.append(f'{ind}for (const auto & e : {expr}) {{')
    out.append(f'{ind}  off = {elem_size_expr(ft, "e")};')
    out.append(f'{ind}}}')


def elem_size_expr(ft: FieldType, expr: str) -> str:
    if ft.is_primitive:
        size = PRIMITIVES[ft.base][1]
        return f'align(off, {size}) + {size}'
    if ft.base == 'string':
        return f'align(off, 4) + 4 + {expr}.size() + 1'
    return f'TypeSupport<{cpp_elem_type(ft)}>::size({expr}, off)'


def emit_field_write(m: Message, f: Field, expr: str, out: List[str], ind: str):
    ft = f.type
    fname = f'{m.name}.{f.name}'
    if ft.string_bound:
        bound_check = (f'if (s.size() > {ft.string_bound}) {{ w.fail("{fname}: string longer '
                       f'than bound {ft.string_bound}"); return; }}')
    else:
        bound_check = None

    def write_elem(e: str, ind2: str):
        if ft.is_primitive:
            out.append(f'{ind2}w.put<{PRIMITIVES[ft.base][0]}>({e});')
        elif ft.base == 'string':
            if bound_check:
                out.append(f'{ind2}{{ const std::string & s = {e}; {bound_check} }}')
            out.append(f'{ind2}w.put_string({e});')
        else:
            out.append(f'{ind2}TypeSupport<{cpp_elem_type(ft)}>::write(w, {e});')

    if ft.array == 'none':
        write_elem(expr, ind)
        return
    if ft.array == 'bounded':
        out.append(f'{ind}if ({expr}.size() > {ft.array_size}) {{ w.fail("{fname}: '
                   f'sequence longer than bound {ft.array_size}"); return; }}')
    if ft.array in ('sequence', 'bounded'):
        out.append(f'{ind}w.put<uint32_t>(static_cast<uint32_t>({expr}.size()));')
    if ft.is_primitive and ft.base != 'bool':
        out.append(f'{ind}w.put_array({expr}.data(), {expr}.size());')
    else:
        out.append(f'{ind}for (const auto & e : {expr}) {{')
        write_elem('e', ind + '  ')
        out.append(f'{ind}}}')


def emit_field_read(m: Message, f: Field, expr: str, out: List[str], ind: str):
    ft = f.type
    label = f'"{f.name}"'

    def read_elem(e: str, ind2: str):
        if ft.is_primitive:
            if ft.base == 'bool':
                out.append(f'{ind2}if (!r.get_bool({e})) {{ return r.fail_in({label}); }}')
            else:
                out.append(f'{ind2}if (!r.get({e})) {{ return r.fail_in({label}); }}')
        elif ft.base == 'string':
            out.append(f'{ind2}if (!r.get_string({e}, {ft.string_bound})) {{ '
                       f'return r.fail_in({label}); }}')
        else:
            out.append(f'{ind2}if (!TypeSupport<{cpp_elem_type(ft)}>::read(r, {e})) {{ '
                       f'return r.fail_in({label}); }}')

    if ft.array == 'none':
        read_elem(expr, ind)
        return
    if ft.array == 'fixed':
        if ft.is_primitive and ft.base != 'bool':
            out.append(f'{ind}if (!r.get_array({expr}.data(), {ft.array_size})) {{ '
                       f'return r.fail_in({label}); }}')
        else:
            out.append(f'{ind}for (auto & e : {expr}) {{')
            read_elem('e', ind + '  ')
            out.append(f'{ind}}}')
        return
    min_elem = PRIMITIVES[ft.base][1] if ft.is_primitive else (5 if ft.base == 'string' else 1)
    bound = ft.array_size if ft.array == 'bounded' else 0
    out.append(f'{ind}{{')
    out.append(f'{ind}  uint32_t n = 0;')
    out.append(f'{ind}  if (!r.get_length(n, {min_elem}, {bound})) {{ return r.fail_in({label}); }}')
    if ft.is_primitive and ft.base != 'bool':
        out.append(f'{ind}  {expr}.resize(n);')
        out.append(f'{ind}  if (!r.get_array({expr}.data(), n)) {{ return r.fail_in({label}); }}')
    elif ft.base == 'bool':
        out.append(f'{ind}  {expr}.assign(n, false);')
        out.append(f'{ind}  for (uint32_t i = 0; i < n; ++i) {{')
        out.append(f'{ind}    bool b = false;')
        out.append(f'{ind}    if (!r.get_bool(b)) {{ return r.fail_in({label}); }}')
        out.append(f'{ind}    {expr}[i] = b;')
        out.append(f'{ind}  }}')
    else:
        out.append(f'{ind}  {expr}.resize(n);')
        out.append(f'{ind}  for (auto & e : {expr}) {{')
        read_elem('e', ind + '    ')
        out.append(f'{ind}  }}')
    out.append(f'{ind}}}')


def emit_field_dynamic(f: Field, expr: str, out: List[str], ind: str):
    ft = f.type
    key = cpp_string(f.name)

    def conv(e: str) -> str:
        if ft.is_primitive:
            return f'DynamicValue::from_primitive({e})'
        if ft.base == 'string':
            return f'DynamicValue({e})'
        return None

    if ft.array == 'none':
        c = conv(expr)
        if c:
            out.append(f'{ind}out.add_member({key}, {c});')
        else:
            out.append(f'{ind}TypeSupport<{cpp_elem_type(ft)}>::to_dynamic({expr}, '
                       f'out.add_member({key}, DynamicValue::make_struct()));')
        return
    if ft.is_primitive and ft.base in ('uint8', 'byte', 'char'):
        out.append(f'{ind}out.add_member({key}, DynamicValue::from_bytes({expr}.data(), '
                   f'{expr}.size()));')
        return
    out.append(f'{ind}{{')
    out.append(f'{ind}  DynamicValue & arr = out.add_member({key}, DynamicValue::make_array());')
    out.append(f'{ind}  arr.reserve({expr}.size());')
    out.append(f'{ind}  for (const auto & e : {expr}) {{')
    c = conv('e')
    if c:
        out.append(f'{ind}    arr.push_back({c});')
    else:
        out.append(f'{ind}    TypeSupport<{cpp_elem_type(ft)}>::to_dynamic(e, '
                   f'arr.push_back(DynamicValue::make_struct()));')
    out.append(f'{ind}  }}')
    out.append(f'{ind}}}')


def emit_type_impl(m: Message, messages: Dict[str, Message], memo, out: List[str]):
    fields = effective_fields(m)
    cpp = m.cpp_name
    ident = m.ident
    # Field table for the dynamic codec.
    out.append(f'// ---- {m.ros_name}')
    out.append(f'const FieldInfo {ident}_fields[] = {{')
    for f in fields:
        ft = f.type
        if ft.is_primitive:
            tid = PRIMITIVES[ft.base][2]
        elif ft.base == 'string':
            tid = 'kString'
        else:
            tid = 'kNested'
        nested = 'nullptr'
        if ft.is_nested:
            nested = f'&TypeSupport<{cpp_elem_type(ft)}>::info'
        arr = {'none': 'kNone', 'fixed': 'kFixed', 'sequence': 'kSequence',
               'bounded': 'kBoundedSequence'}[ft.array]
        default = cpp_string(f.default) if f.default is not None else '""'
        out.append(f'  {{{cpp_string(f.name)}, TypeId::{tid}, {nested}, ArrayKind::{arr}, '
                   f'{ft.array_size}, {ft.string_bound}, {default}}},')
    out.append('};')
    out.append(f'const char {ident}_schema[] =')
    out.append('    ' + cpp_raw_string(schema_text(m, messages)) + ';')
    out.append(f'const char {ident}_definition[] =')
    out.append('    ' + cpp_raw_string(m.text) + ';')
    fixed = 'true' if is_fixed_size(m, messages, memo) else 'false'
    out.append('}  // namespace')
    out.append('')
    out.append(f'const TypeInfo & TypeSupport<{cpp}>::info()')
    out.append('{')
    out.append(f'  static const TypeInfo info{{')
    out.append(f'    "{m.ros_name}", "{m.dds_name}", "{m.short_name}",')
    out.append(f'    {ident}_schema, {ident}_definition, {fixed}, {"true" if not m.fields else "false"},')
    out.append(f'    {ident}_fields, {len(fields)}}};')
    out.append('  return info;')
    out.append('}')
    out.append('')
    out.append(f'std::size_t TypeSupport<{cpp}>::size([[maybe_unused]] const {cpp} & msg, std::size_t off)')
    out.append('{')
    for f in fields:
        emit_field_size(f, f'msg.{member_name(f.name)}', out, '  ')
    out.append('  return off;')
    out.append('}')
    out.append('')
    out.append(f'void TypeSupport<{cpp}>::write(CdrWriter & w, const {cpp} & msg)')
    out.append('{')
    for f in fields:
        emit_field_write(m, f, f'msg.{member_name(f.name)}', out, '  ')
    out.append('}')
    out.append('')
    out.append(f'bool TypeSupport<{cpp}>::read(CdrReader & r, {cpp} & msg)')
    out.append('{')
    for f in fields:
        emit_field_read(m, f, f'msg.{member_name(f.name)}', out, '  ')
    out.append('  return true;')
    out.append('}')
    out.append('')
    out.append(f'void TypeSupport<{cpp}>::to_dynamic(const {cpp} & msg, DynamicValue & out)')
    out.append('{')
    if not m.fields:
        out.append('  (void)msg;')
        out.append('  (void)out;')
    for f in m.fields:
        emit_field_dynamic(f, f'msg.{member_name(f.name)}', out, '  ')
    out.append('}')
    out.append('')
    out.append('namespace')
    out.append('{')


def emit_source(pkg: str, pkg_messages: List[Message], pkg_services: List[Service],
                messages: Dict[str, Message]) -> str:
    memo: Dict[str, bool] = {}
    headers = sorted({header_path(m) for m in pkg_messages})
    out = [f'// Generated by mantis_idl.py for package {pkg}. Do not edit.', '']
    for h in headers:
        out.append(f'#include "{h}"')
    out += ['', '#include "mantis_interfaces/cdr.hpp"', '#include "mantis_interfaces/dynamic.hpp"',
            '#include "mantis_interfaces/registry.hpp"', '#include "mantis_interfaces/type_info.hpp"',
            '', 'namespace mantis_interfaces', '{', 'namespace', '{',
            'constexpr std::size_t align(std::size_t off, std::size_t a) '
            '{ return (off + a - 1) & ~(a - 1); }']
    for m in pkg_messages:
        emit_type_impl(m, messages, memo, out)
    for s in pkg_services:
        schema = (f'{DELIMITER}\nSRV: {s.ros_name}\n{s.text.rstrip(chr(10))}\n')
        out.append(f'const char {s.package}__srv__{s.name}_schema[] =')
        out.append('    ' + cpp_raw_string(schema) + ';')
    out.append('}  // namespace')
    out.append('')
    for s in pkg_services:
        out.append(f'const ServiceInfo & ServiceSupport<::{s.package}::srv::{s.name}>::info()')
        out.append('{')
        out.append('  static const ServiceInfo info{')
        out.append(f'    "{s.ros_name}", "{s.package}::srv::dds_::{s.name}_",')
        out.append(f'    &TypeSupport<::{s.package}::srv::{s.name}_Request>::info(),')
        out.append(f'    &TypeSupport<::{s.package}::srv::{s.name}_Response>::info(),')
        out.append(f'    {s.package}__srv__{s.name}_schema}};')
        out.append('  return info;')
        out.append('}')
        out.append('')
    # Registration: a table of entries the registry picks up at load time.
    out.append('namespace')
    out.append('{')
    out.append('const Registration kRegistration[] = {')
    for m in pkg_messages:
        out.append(f'  make_registration<{m.cpp_name}>(),')
    out.append('};')
    out.append('const ServiceInfo & (* const kServices[])() = {')
    for s in pkg_services:
        out.append(f'  &ServiceSupport<::{s.package}::srv::{s.name}>::info,')
    if not pkg_services:
        out.append('  nullptr,')
    out.append('};')
    out.append(f'const bool kRegistered = register_package("{pkg}", kRegistration, '
               f'{len(pkg_messages)}, kServices, {len(pkg_services)});')
    out.append('}  // namespace')
    out.append('}  // namespace mantis_interfaces')
    out.append('')
    return '\n'.join(out)


# ---- RIHS01 type hashes (REP-2011), as rosidl_generator_type_description computes them ----
#
# The hash is SHA-256 over the JSON text of the type's TypeDescription
# (type_description_interfaces): the type itself and every type it refers to,
# sorted by name, each a list of fields {name, type {type_id, capacity,
# string_capacity, nested_type_name}} in definition order (default values and
# constants are not part of it). .msg types are seen as rosidl's IDL sees
# them: char is uint8, an empty message has the placeholder uint8 member.

FIELD_TYPE_IDS = {  # type_description_interfaces/msg/FieldType
    'nested': 1, 'int8': 2, 'uint8': 3, 'int16': 4, 'uint16': 5, 'int32': 6, 'uint32': 7,
    'int64': 8, 'uint64': 9, 'float32': 10, 'float64': 11, 'char': 3, 'bool': 15, 'byte': 16,
    'string': 17, 'wstring': 18, 'bounded_string': 21, 'bounded_wstring': 22,
}
ARRAY_TYPE_ID_OFFSET = {'none': 0, 'fixed': 48, 'bounded': 96, 'sequence': 144}

# Every service's implicit _Event message refers to this rosidl-provided type.
SERVICE_EVENT_INFO = 'service_msgs/msg/ServiceEventInfo'


def hash_field(name: str, ft: FieldType) -> dict:
    if ft.is_nested:
        base, nested = 'nested', msg_ref(ft.base)
    elif ft.is_string:
        base = ('bounded_' + ft.base) if ft.string_bound else ft.base
        nested = ''
    else:
        base, nested = ft.base, ''
    return {
        'name': name,
        'type': {
            'type_id': FIELD_TYPE_IDS[base] + ARRAY_TYPE_ID_OFFSET[ft.array],
            'capacity': ft.array_size if ft.array in ('fixed', 'bounded') else 0,
            'string_capacity': ft.string_bound,
            'nested_type_name': nested,
        },
    }


def individual_descriptions(messages: Dict[str, Message], services: List[Service]) -> Dict[str, dict]:
    """Every type by ROS name -> IndividualTypeDescription (as a dict, hashing order)."""
    out = {}
    for m in messages.values():
        out[m.ros_name] = {'type_name': m.ros_name,
                           'fields': [hash_field(f.name, f.type) for f in effective_fields(m)]}
    out[SERVICE_EVENT_INFO] = {'type_name': SERVICE_EVENT_INFO, 'fields': [
        hash_field('event_type', FieldType('uint8')),
        hash_field('stamp', FieldType('builtin_interfaces/Time')),
        hash_field('client_gid', FieldType('char', array='fixed', array_size=16)),
        hash_field('sequence_number', FieldType('int64')),
    ]}
    for s in services:
        def nested(name, field_name, array='none', size=0):
            d = hash_field(field_name, FieldType('x/y', array=array, array_size=size))
            d['type']['nested_type_name'] = f'{s.package}/srv/{name}'
            return d
        event = s.name + '_Event'
        info = hash_field('info', FieldType('builtin_interfaces/Time'))
        info['type']['nested_type_name'] = SERVICE_EVENT_INFO
        out[f'{s.package}/srv/{event}'] = {'type_name': f'{s.package}/srv/{event}', 'fields': [
            info,
            nested(s.name + '_Request', 'request', 'bounded', 1),
            nested(s.name + '_Response', 'response', 'bounded', 1),
        ]}
        out[s.ros_name] = {'type_name': s.ros_name, 'fields': [
            nested(s.name + '_Request', 'request_message'),
            nested(s.name + '_Response', 'response_message'),
            nested(event, 'event_message'),
        ]}
    return out


def type_hash(type_name: str, descriptions: Dict[str, dict]) -> str:
    """RIHS01_<sha256 hex> of `type_name` with its referenced types."""
    refs = set()
    pending = [f['type']['nested_type_name'] for f in descriptions[type_name]['fields']]
    while pending:
        n = pending.pop()
        if n and n not in refs:
            if n not in descriptions:
                raise IdlError(f'type hash of {type_name}: unknown referenced type {n}')
            refs.add(n)
            pending.extend(f['type']['nested_type_name'] for f in descriptions[n]['fields'])
    full = {'type_description': descriptions[type_name],
            'referenced_type_descriptions': [descriptions[n] for n in sorted(refs)]}
    text = json.dumps(full, ensure_ascii=True, allow_nan=False, indent=None,
                      separators=(', ', ': '), sort_keys=False)
    return 'RIHS01_' + hashlib.sha256(text.encode('utf-8')).hexdigest()


def emit_type_hashes(messages: Dict[str, Message], services: List[Service]) -> str:
    """src/type_hashes.cpp: mantis_interfaces::type_hash() (include/mantis_interfaces/type_hash.hpp)."""
    descriptions = individual_descriptions(messages, services)
    names = sorted(list(messages) + [s.ros_name for s in services] +
                   [f'{s.package}/srv/{s.name}_Event' for s in services])
    out = ['// Generated by mantis_idl.py. Do not edit.',
           '#include "mantis_interfaces/type_hash.hpp"', '',
           '#include <algorithm>', '#include <array>', '#include <utility>', '',
           'namespace mantis_interfaces {', '', 'namespace {', '',
           f'constexpr std::array<std::pair<std::string_view, std::string_view>, {len(names)}> kHashes{{{{']
    for n in names:
        out.append(f'  {{"{n}", "{type_hash(n, descriptions)}"}},')
    out += ['}};', '', '}  // namespace', '',
            'std::string_view type_hash(std::string_view ros_type_name)',
            '{',
            '  const auto it = std::lower_bound(',
            '    kHashes.begin(), kHashes.end(), ros_type_name,',
            '    [](const auto & entry, std::string_view name) {return entry.first < name;});',
            '  if (it == kHashes.end() || it->first != ros_type_name) {',
            '    return {};',
            '  }',
            '  return it->second;',
            '}', '', '}  // namespace mantis_interfaces', '']
    return '\n'.join(out)


def emit_all_types(messages: Dict[str, Message], services: List[Service], headers) -> str:
    """X-macro lists of every type, for tests and tools that iterate over all of them."""
    out = ['// Generated by mantis_idl.py. Do not edit. Not part of the public API.',
           '#ifndef MANTIS_INTERFACES__DETAIL__ALL_TYPES_HPP_',
           '#define MANTIS_INTERFACES__DETAIL__ALL_TYPES_HPP_', '']
    for h in sorted(headers):
        out.append(f'#include "{h}"')
    out.append('')
    out.append('#define MANTIS_INTERFACES_FOR_EACH_MESSAGE(X) \\')
    names = sorted(m.cpp_name for m in messages.values())
    for n in names:
        out.append(f'  X({n}) \\')
    out.append('')
    out.append('#define MANTIS_INTERFACES_FOR_EACH_SERVICE(X) \\')
    for s in sorted(services, key=lambda s: s.ros_name):
        out.append(f'  X(::{s.package}::srv::{s.name}) \\')
    out.append('')
    out.append('#endif  // MANTIS_INTERFACES__DETAIL__ALL_TYPES_HPP_')
    out.append('')
    return '\n'.join(out)


def plan(root: str):
    messages, services, packages = load_all(root)
    headers: Dict[str, Tuple[List[Message], Optional[Service]]] = {}
    for m in messages.values():
        if m.kind == 'msg':
            headers[header_path(m)] = ([m], None)
    for s in services:
        headers[header_path(s.request)] = ([s.request, s.response], s)
    return messages, services, packages, headers


def write_if_changed(path: str, text: str):
    os.makedirs(os.path.dirname(path), exist_ok=True)
    if os.path.exists(path):
        with open(path, encoding='utf-8') as f:
            if f.read() == text:
                return
    with open(path, 'w', encoding='utf-8') as f:
        f.write(text)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split('\n')[0])
    ap.add_argument('--root', required=True, help='folder with <pkg>/msg and <pkg>/srv')
    ap.add_argument('--out', required=True, help='output folder (include/ and src/ inside)')
    ap.add_argument('--list-outputs', action='store_true',
                    help='print the files that would be generated, one per line, and exit')
    ap.add_argument('--list-inputs', action='store_true',
                    help='print the definition files read, one per line, and exit')
    args = ap.parse_args(argv)
    try:
        messages, services, packages, headers = plan(args.root)
    except IdlError as e:
        print(f'mantis_idl: error: {e}', file=sys.stderr)
        return 1
    sources = {pkg: os.path.join(args.out, 'src', f'{pkg}.cpp') for pkg in packages}
    all_types_header = os.path.join(args.out, 'include', 'mantis_interfaces', 'detail',
                                    'all_types.hpp')
    hashes_source = os.path.join(args.out, 'src', 'type_hashes.cpp')
    if args.list_outputs:
        print(all_types_header)
        for h in sorted(headers):
            print(os.path.join(args.out, 'include', h))
        for pkg in packages:
            print(sources[pkg])
        print(hashes_source)
        return 0
    if args.list_inputs:
        for p in sorted({m.path for m in messages.values()}):
            print(p)
        return 0
    try:
        for h, (group, service) in sorted(headers.items()):
            write_if_changed(os.path.join(args.out, 'include', h),
                             emit_header(group, service, messages))
        write_if_changed(all_types_header, emit_all_types(messages, services, headers))
        write_if_changed(hashes_source, emit_type_hashes(messages, services))
        for pkg in packages:
            pm = [m for m in messages.values() if m.package == pkg]
            pm.sort(key=lambda m: (m.kind, m.name))
            ps = [s for s in services if s.package == pkg]
            write_if_changed(sources[pkg], emit_source(pkg, pm, ps, messages))
    except IdlError as e:
        print(f'mantis_idl: error: {e}', file=sys.stderr)
        return 1
    return 0


if __name__ == '__main__':
    sys.exit(main())
