"""A writer for new [MS-CFB] compound files (version 3, 512-byte sectors).

olefile reads compound files and can overwrite a stream of the same length, but cannot
create one, so vbaProject.bin is written here. The writer takes every stream at once
and lays the file out in one pass: header, directory, mini FAT, mini stream, large
streams, FAT. Streams shorter than 4096 bytes live in the mini stream, as [MS-CFB]
requires. Sibling entries form a red-black tree ([MS-CFB] 2.6.4): a size-balanced
binary tree whose incomplete last level is red and every other node black.
Timestamps and CLSIDs are zero, so the same input always gives the same bytes.
"""

from __future__ import annotations

import struct
from dataclasses import dataclass, field

SECTOR_SIZE = 512
MINI_SECTOR_SIZE = 64
MINI_STREAM_CUTOFF = 4096
_ENTRIES_PER_SECTOR = SECTOR_SIZE // 128
_IDS_PER_SECTOR = SECTOR_SIZE // 4
_HEADER_DIFAT_SLOTS = 109

_FREESECT = 0xFFFFFFFF
_ENDOFCHAIN = 0xFFFFFFFE
_FATSECT = 0xFFFFFFFD
_NOSTREAM = 0xFFFFFFFF

_STORAGE, _STREAM, _ROOT = 1, 2, 5
_RED, _BLACK = 0, 1
_SIGNATURE = bytes.fromhex("D0CF11E0A1B11AE1")


class CfbError(ValueError):
    """Streams that cannot be written as a compound file."""


@dataclass
class _Entry:
    name: str
    kind: int
    data: bytes = b""
    children: list["_Entry"] = field(default_factory=list)
    sid: int = 0
    left: int = _NOSTREAM
    right: int = _NOSTREAM
    child: int = _NOSTREAM
    color: int = _BLACK
    start: int = _ENDOFCHAIN


def write_compound_file(streams: dict[str, bytes]) -> bytes:
    """Bytes of a compound file holding ``streams``, keyed by '/'-separated path.

    Storages are created for every folder named in a path, e.g. ``"VBA/dir"`` puts the
    stream ``dir`` in the storage ``VBA``.
    """
    root = _tree(streams)
    entries = _number_entries(root)
    for entry in entries:
        if entry.children:
            entry.child = _link_siblings(entry.children)

    small = [e for e in entries if e.kind == _STREAM and 0 < len(e.data) < MINI_STREAM_CUTOFF]
    large = [e for e in entries if e.kind == _STREAM and len(e.data) >= MINI_STREAM_CUTOFF]

    mini_fat: list[int] = []
    mini_stream = bytearray()
    for entry in small:
        entry.start = len(mini_fat)
        count = _sectors(len(entry.data), MINI_SECTOR_SIZE)
        mini_fat += list(range(entry.start + 1, entry.start + count)) + [_ENDOFCHAIN]
        mini_stream += entry.data.ljust(count * MINI_SECTOR_SIZE, b"\x00")
    root.data = bytes(mini_stream)

    dir_count = _sectors(len(entries) * 128, SECTOR_SIZE)
    minifat_count = _sectors(len(mini_fat) * 4, SECTOR_SIZE)
    chains: list[int] = []  # sector count of each region, in file order
    chains.append(dir_count)
    chains.append(minifat_count)
    next_sector = dir_count + minifat_count
    for entry in ([root] if mini_stream else []) + large:
        entry.start = next_sector
        count = _sectors(len(entry.data), SECTOR_SIZE)
        chains.append(count)
        next_sector += count
    data_sectors = next_sector
    fat_count = 1
    while fat_count * _IDS_PER_SECTOR < data_sectors + fat_count:
        fat_count += 1
    if fat_count > _HEADER_DIFAT_SLOTS:
        raise CfbError(f"streams too large for this writer ({data_sectors} sectors; "
                       f"at most about {_HEADER_DIFAT_SLOTS * _IDS_PER_SECTOR} fit without DIFAT sectors)")

    fat: list[int] = []
    for count in chains:
        first = len(fat)
        if count:
            fat += list(range(first + 1, first + count)) + [_ENDOFCHAIN]
    fat += [_FATSECT] * fat_count
    fat += [_FREESECT] * (fat_count * _IDS_PER_SECTOR - len(fat))

    body = bytearray()
    body += _pad(b"".join(_directory_entry(e) for e in entries), SECTOR_SIZE, _unused_entry())
    body += _pad(_ids(mini_fat), SECTOR_SIZE, _ids([_FREESECT]))
    for entry in ([root] if mini_stream else []) + large:
        body += _pad(entry.data, SECTOR_SIZE, b"\x00")
    body += _ids(fat)

    header = _header(
        fat_sectors=list(range(data_sectors, data_sectors + fat_count)),
        first_dir=0,
        first_minifat=dir_count if minifat_count else _ENDOFCHAIN,
        minifat_count=minifat_count,
    )
    return header + bytes(body)


def _tree(streams: dict[str, bytes]) -> _Entry:
    """Root entry with storages and streams built from the paths."""
    root = _Entry("Root Entry", _ROOT)
    for path, data in streams.items():
        parts = path.split("/")
        if any(not part or len(part) > 31 for part in parts):
            raise CfbError(f"bad stream path {path!r}: names must be 1 to 31 characters")
        parent = root
        for name in parts[:-1]:
            found = next((c for c in parent.children if c.name == name), None)
            if found is None:
                found = _Entry(name, _STORAGE)
                parent.children.append(found)
            elif found.kind != _STORAGE:
                raise CfbError(f"{path!r}: {name!r} is a stream, not a storage")
            parent = found
        if any(c.name.upper() == parts[-1].upper() for c in parent.children):
            raise CfbError(f"duplicate entry name in {path!r}")
        parent.children.append(_Entry(parts[-1], _STREAM, bytes(data)))
    return root


def _number_entries(root: _Entry) -> list[_Entry]:
    """Directory order: root first, then breadth first."""
    order, queue = [], [root]
    while queue:
        entry = queue.pop(0)
        entry.sid = len(order)
        order.append(entry)
        queue += entry.children
    return order


def _sort_key(entry: _Entry) -> tuple[int, str]:
    """[MS-CFB] 2.6.4 order: shorter names first, then by upper-cased name."""
    return len(entry.name), entry.name.upper()


def _link_siblings(children: list[_Entry]) -> int:
    """Arrange siblings as a red-black tree and return the id of its root."""
    ordered = sorted(children, key=_sort_key)
    full_levels = (len(ordered) + 1).bit_length() - 1

    def build(low: int, high: int, depth: int) -> int:
        if low >= high:
            return _NOSTREAM
        middle = (low + high) // 2
        node = ordered[middle]
        node.color = _RED if depth >= full_levels else _BLACK
        node.left = build(low, middle, depth + 1)
        node.right = build(middle + 1, high, depth + 1)
        return node.sid

    return build(0, len(ordered), 0)


def _directory_entry(entry: _Entry) -> bytes:
    """One 128-byte directory entry ([MS-CFB] 2.6.1)."""
    name = entry.name.encode("utf-16-le") + b"\x00\x00"
    size = len(entry.data) if entry.kind in (_STREAM, _ROOT) else 0
    start = entry.start if size else (_ENDOFCHAIN if entry.kind != _STORAGE else 0)
    return struct.pack(
        "<64sHBBIII16sIQQIQ",
        name, len(name), entry.kind, entry.color,
        entry.left, entry.right, entry.child,
        b"\x00" * 16, 0, 0, 0, start, size,
    )


def _unused_entry() -> bytes:
    return struct.pack("<64sHBBIII16sIQQIQ", b"", 0, 0, 0, _NOSTREAM, _NOSTREAM, _NOSTREAM,
                       b"\x00" * 16, 0, 0, 0, 0, 0)


def _header(fat_sectors: list[int], first_dir: int, first_minifat: int, minifat_count: int) -> bytes:
    """The 512-byte file header ([MS-CFB] 2.2)."""
    difat = fat_sectors + [_FREESECT] * (_HEADER_DIFAT_SLOTS - len(fat_sectors))
    return _SIGNATURE + struct.pack(
        "<16sHHHHH6sIIIIIIIII",
        b"\x00" * 16, 0x003E, 0x0003, 0xFFFE, 9, 6, b"\x00" * 6,
        0, len(fat_sectors), first_dir, 0, MINI_STREAM_CUTOFF,
        first_minifat, minifat_count, _ENDOFCHAIN, 0,
    ) + _ids(difat)


def _sectors(size: int, sector_size: int) -> int:
    return -(-size // sector_size)


def _ids(values: list[int]) -> bytes:
    return struct.pack(f"<{len(values)}I", *values)


def _pad(data: bytes, size: int, filler: bytes) -> bytes:
    """``data`` extended with copies of ``filler`` to a multiple of ``size``."""
    missing = -len(data) % size
    return data + filler * (missing // len(filler))
