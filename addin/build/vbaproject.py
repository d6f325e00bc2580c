"""vbaProject.bin from VBA source text, following [MS-OVBA].

The project holds source only: every module stream is its compressed source at offset 0
and the _VBA_PROJECT stream carries version 0xFFFF, which tells Office that there is no
compiled cache to trust, so it compiles the source on first open (xlwings's own
quickstart_standalone.xlsm ships its xlwings module the same way).

Streams written ([MS-OVBA] 2.2): ``PROJECT`` (text properties), ``PROJECTwm`` (module
names in MBCS and UTF-16), ``VBA/_VBA_PROJECT``, ``VBA/dir`` (compressed records
describing the project, its references and modules) and one ``VBA/<module>`` stream per
module. Everything is derived from the inputs, so a build is byte-for-byte repeatable.
"""

from __future__ import annotations

import hashlib
import re
import struct
import uuid
from dataclasses import dataclass

from addin.build.cfb import write_compound_file
from addin.build.ovba import compress

CODE_PAGE = 1252
ENCODING = "cp1252"
PROCEDURAL, DOCUMENT, CLASS = "procedural", "document", "class"

WORKBOOK_BASE = "0{00020819-0000-0000-C000-000000000046}"
WORKSHEET_BASE = "0{00020820-0000-0000-C000-000000000046}"
CLASS_BASE = "0{FCFB3D2A-A0FA-1068-A738-08002B3371B5}"

_STDOLE = ("stdole", "*\\G{00020430-0000-0000-C000-000000000046}#2.0#0#"
                     "C:\\Windows\\System32\\stdole2.tlb#OLE Automation")
_HOST_EXTENDER = "&H00000001={3832D640-CF90-11CF-8E43-00A0C911005A};VBE;&H00000000"
_VBA_PROJECT_STREAM = b"\xCC\x61\xFF\xFF\x00\x00\x00"
VISIBLE = b"\xFF"
_NAME = re.compile(r'^Attribute VB_Name = "([A-Za-z][A-Za-z0-9_]*)"', re.MULTILINE)


class VbaProjectError(ValueError):
    """VBA sources that cannot form a project."""


@dataclass(frozen=True)
class Module:
    """One VBA module: its name, kind and the source text as stored (CRLF lines)."""

    name: str
    kind: str
    source: str


def crlf(text: str) -> str:
    """``text`` with every line ending as CRLF, the way VBA stores source."""
    return text.replace("\r\n", "\n").replace("\n", "\r\n")


def module_name(source: str) -> str:
    """The ``Attribute VB_Name`` of a module's source."""
    match = _NAME.search(source)
    if not match:
        raise VbaProjectError('VBA source has no line Attribute VB_Name = "..."')
    return match.group(1)


def standard_module(source: str) -> Module:
    """A procedural module from the text of a .bas file."""
    return Module(module_name(source), PROCEDURAL, crlf(source))


def class_module(cls_text: str) -> Module:
    """A class module from the text of an exported .cls file.

    The export's ``VERSION 1.0 CLASS`` / ``BEGIN`` ... ``END`` header is not part of the
    stored source; the VBA editor stores the class's base and two more attributes
    instead, as Office writes them.
    """
    lines = crlf(cls_text).split("\r\n")
    if lines[:2] != ["VERSION 1.0 CLASS", "BEGIN"] or "END" not in lines:
        raise VbaProjectError("class module text must start with VERSION 1.0 CLASS / BEGIN ... END")
    lines = lines[lines.index("END") + 1:]
    out = []
    for line in lines:
        out.append(line)
        if line.startswith("Attribute VB_Name = "):
            out.append(f'Attribute VB_Base = "{CLASS_BASE}"')
        elif line.startswith("Attribute VB_Exposed = "):
            out += ["Attribute VB_TemplateDerived = False", "Attribute VB_Customizable = False"]
    source = "\r\n".join(out)
    return Module(module_name(source), CLASS, source)


def document_module(name: str, base: str) -> Module:
    """An empty document module (ThisWorkbook or a sheet) with Office's attributes."""
    attributes = [
        f'Attribute VB_Name = "{name}"',
        f'Attribute VB_Base = "{base}"',
        "Attribute VB_GlobalNameSpace = False",
        "Attribute VB_Creatable = False",
        "Attribute VB_PredeclaredId = True",
        "Attribute VB_Exposed = True",
        "Attribute VB_TemplateDerived = False",
        "Attribute VB_Customizable = True",
    ]
    return Module(name, DOCUMENT, "\r\n".join(attributes) + "\r\n")


def build_vba_project(project_name: str, modules: list[Module]) -> bytes:
    """The bytes of a vbaProject.bin holding ``modules``."""
    _check(project_name, modules)
    project_id = "{" + str(uuid.UUID(bytes=hashlib.md5(
        (project_name + "".join(m.name for m in modules)).encode()).digest())).upper() + "}"
    streams = {
        "PROJECT": _project_stream(project_name, project_id, modules),
        "PROJECTwm": _project_wm_stream(modules),
        "VBA/_VBA_PROJECT": _VBA_PROJECT_STREAM,
        "VBA/dir": compress(_dir_stream(project_name, modules)),
    }
    for module in modules:
        streams["VBA/" + module.name] = compress(_encode(module.source, module.name))
    return write_compound_file(streams)


def _check(project_name: str, modules: list[Module]) -> None:
    if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,30}", project_name):
        raise VbaProjectError(f"project name {project_name!r} is not a VBA identifier")
    seen = set()
    for module in modules:
        if module.kind not in (PROCEDURAL, DOCUMENT, CLASS):
            raise VbaProjectError(f"module {module.name}: unknown kind {module.kind!r}")
        if not re.fullmatch(r"[A-Za-z][A-Za-z0-9_]{0,30}", module.name):
            raise VbaProjectError(f"module name {module.name!r} is not a VBA identifier of up to 31 characters")
        if module.name.upper() in seen:
            raise VbaProjectError(f"two modules are named {module.name}")
        seen.add(module.name.upper())
        if module_name(module.source) != module.name:
            raise VbaProjectError(f"module {module.name}: its source says VB_Name {module_name(module.source)}")


def _encode(text: str, where: str) -> bytes:
    try:
        return text.encode(ENCODING)
    except UnicodeEncodeError as error:
        raise VbaProjectError(f"{where}: character {text[error.start]!r} is not in code page {CODE_PAGE}") from None


# --- PROJECT and PROJECTwm ([MS-OVBA] 2.3.1, 2.3.3) -------------------------------

def _project_stream(project_name: str, project_id: str, modules: list[Module]) -> bytes:
    lines = [f'ID="{project_id}"']
    for module in modules:
        if module.kind == DOCUMENT:
            lines.append(f"Document={module.name}/&H00000000")
        elif module.kind == CLASS:
            lines.append(f"Class={module.name}")
        else:
            lines.append(f"Module={module.name}")
    seed = hashlib.md5(project_id.encode()).digest()
    lines += [
        f'Name="{project_name}"',
        'HelpContextID="0"',
        'VersionCompatible32="393222000"',
        # not protected, no password, visible ([MS-OVBA] ProjectProtectionState, ProjectPassword, ProjectVisibilityState)
        f'CMG="{encrypt(project_id, bytes(4), seed[0], seed[1:4])}"',
        f'DPB="{encrypt(project_id, bytes(1), seed[4], seed[5:8])}"',
        f'GC="{encrypt(project_id, VISIBLE, seed[8], seed[9:12])}"',
        "",
        "[Host Extender Info]",
        _HOST_EXTENDER,
        "",
        "[Workspace]",
    ]
    lines += [f"{m.name}=0, 0, 0, 0, C" for m in modules]
    return ("\r\n".join(lines) + "\r\n").encode(ENCODING)


def encrypt(project_id: str, data: bytes, seed: int, filler: bytes) -> str:
    """[MS-OVBA] 2.4.3.2 data encryption, as upper-case hex.

    ``seed`` is the random first byte; ``filler`` supplies the ignored bytes (as many as
    the seed asks for, at most three).
    """
    version, project_key = 2, sum(project_id.encode(ENCODING)) & 0xFF
    out = bytearray([seed, seed ^ version, seed ^ project_key])
    unencrypted_1, encrypted_1, encrypted_2 = project_key, out[2], out[1]
    ignored = filler[:(seed & 6) // 2]
    for byte in ignored + struct.pack("<I", len(data)) + data:
        encrypted = ((encrypted_2 + unencrypted_1) & 0xFF) ^ byte
        out.append(encrypted)
        encrypted_2, encrypted_1, unencrypted_1 = encrypted_1, encrypted, byte
    return out.hex().upper()


def _project_wm_stream(modules: list[Module]) -> bytes:
    out = bytearray()
    for module in modules:
        out += module.name.encode(ENCODING) + b"\x00" + module.name.encode("utf-16-le") + b"\x00\x00"
    return bytes(out + b"\x00\x00")


# --- dir stream ([MS-OVBA] 2.3.4.2) ------------------------------------------------

def _record(record_id: int, payload: bytes) -> bytes:
    return struct.pack("<HI", record_id, len(payload)) + payload


def _text_records(id_mbcs: int, id_unicode: int, text: str) -> bytes:
    """A record pair holding ``text`` in the code page and in UTF-16."""
    return _record(id_mbcs, text.encode(ENCODING)) + _record(id_unicode, text.encode("utf-16-le"))


def _u32(value: int) -> bytes:
    return struct.pack("<I", value)


def _u16(value: int) -> bytes:
    return struct.pack("<H", value)


def _dir_stream(project_name: str, modules: list[Module]) -> bytes:
    out = bytearray()
    out += _record(0x0001, _u32(1))            # PROJECTSYSKIND: 32-bit Windows
    out += _record(0x0002, _u32(0x0409))       # PROJECTLCID
    out += _record(0x0014, _u32(0x0409))       # PROJECTLCIDINVOKE
    out += _record(0x0003, _u16(CODE_PAGE))    # PROJECTCODEPAGE
    out += _record(0x0004, project_name.encode(ENCODING))  # PROJECTNAME
    out += _text_records(0x0005, 0x0040, "")   # PROJECTDOCSTRING
    out += _text_records(0x0006, 0x003D, "")   # PROJECTHELPFILEPATH (two copies)
    out += _record(0x0007, _u32(0))            # PROJECTHELPCONTEXT
    out += _record(0x0008, _u32(0))            # PROJECTLIBFLAGS
    out += struct.pack("<HIIH", 0x0009, 4, 1, 0)  # PROJECTVERSION 1.0 (fixed size 4 + 2)
    out += _text_records(0x000C, 0x003C, "")   # PROJECTCONSTANTS

    name, libid = _STDOLE
    out += _text_records(0x0016, 0x003E, name)  # REFERENCENAME
    libid_bytes = libid.encode(ENCODING)
    out += _record(0x000D, _u32(len(libid_bytes)) + libid_bytes + _u32(0) + _u16(0))  # REFERENCEREGISTERED

    out += _record(0x000F, _u16(len(modules)))  # PROJECTMODULES count
    out += _record(0x0013, _u16(0xFFFF))        # PROJECTCOOKIE
    for module in modules:
        out += _record(0x0019, module.name.encode(ENCODING))        # MODULENAME
        out += _record(0x0047, module.name.encode("utf-16-le"))     # MODULENAMEUNICODE
        out += _text_records(0x001A, 0x0032, module.name)           # MODULESTREAMNAME
        out += _text_records(0x001C, 0x0048, "")                    # MODULEDOCSTRING
        out += _record(0x0031, _u32(0))                             # MODULEOFFSET: source at 0
        out += _record(0x001E, _u32(0))                             # MODULEHELPCONTEXT
        out += _record(0x002C, _u16(0xFFFF))                        # MODULECOOKIE
        out += _record(0x0021 if module.kind == PROCEDURAL else 0x0022, b"")  # MODULETYPE
        out += _record(0x002B, b"")                                 # module terminator
    out += _record(0x0010, b"")                                     # dir terminator
    return bytes(out)
