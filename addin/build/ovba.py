"""MS-OVBA run-length compression of VBA source and the dir stream.

Implements [MS-OVBA] 2.4.1 "Compression and Decompression": a CompressedContainer is a
signature byte 0x01 followed by chunks, each holding at most 4096 decompressed bytes.
A chunk is a 2-byte header (size - 3 in bits 0-11, signature 0b011 in bits 12-14, the
compressed flag in bit 15) and either token sequences (a flag byte, then eight literal
bytes or 2-byte copy tokens) or 4096 raw bytes.

The compressor finds matches with a hash chain over 3-byte prefixes instead of the
specification's exhaustive backward scan: any match it emits is a valid copy token, so
the output decompresses to the input even though it may differ byte-for-byte from the
output Office would write.
"""

from __future__ import annotations

CHUNK_SIZE = 4096
_SIGNATURE = 0x01
_CHUNK_SIGNATURE = 0b011
_MAX_COMPRESSED_CHUNK = 4098  # header + 4096 bytes of data
_MAX_CANDIDATES = 256  # bound on the hash chain walked per position


class OvbaError(ValueError):
    """A compressed container that does not follow [MS-OVBA] 2.4.1."""


def _copy_token_help(difference: int) -> tuple[int, int]:
    """Bit count of the offset field and the maximum match length ([MS-OVBA] "CopyToken Help").

    ``difference`` is how many bytes of the current chunk are already decompressed.
    """
    bit_count = max((difference - 1).bit_length(), 4)
    maximum_length = (0xFFFF >> bit_count) + 3
    return bit_count, maximum_length


def compress(data: bytes) -> bytes:
    """Compress ``data`` into an MS-OVBA CompressedContainer."""
    out = bytearray([_SIGNATURE])
    for start in range(0, len(data), CHUNK_SIZE):
        out += _compress_chunk(data, start, min(start + CHUNK_SIZE, len(data)))
    return bytes(out)


def _compress_chunk(data: bytes, start: int, end: int) -> bytes:
    """One CompressedChunk for ``data[start:end]`` ([MS-OVBA] "Compressing a DecompressedChunk")."""
    body = bytearray()
    chains: dict[bytes, list[int]] = {}
    current = start
    while current < end:
        flag_index = len(body)
        body.append(0)
        flags = 0
        for bit in range(8):
            if current >= end:
                break
            offset, length = _best_match(data, start, current, end, chains)
            if length:
                bit_count, _ = _copy_token_help(current - start)
                token = ((offset - 1) << (16 - bit_count)) | (length - 3)
                body += token.to_bytes(2, "little")
                flags |= 1 << bit
            else:
                length = 1
                body.append(data[current])
            for position in range(current, current + length):
                if position + 3 <= end:
                    chains.setdefault(data[position:position + 3], []).append(position)
            current += length
        body[flag_index] = flags
        if len(body) + 2 > _MAX_COMPRESSED_CHUNK:
            return _raw_chunk(data, start, end)
    header = (len(body) + 2 - 3) | (_CHUNK_SIGNATURE << 12) | 0x8000
    return header.to_bytes(2, "little") + bytes(body)


def _best_match(data: bytes, start: int, current: int, end: int,
                chains: dict[bytes, list[int]]) -> tuple[int, int]:
    """Longest earlier match in this chunk for ``data[current:]``: (offset, length) or (0, 0).

    Matches may overlap the current position, as the specification allows.
    """
    if current + 3 > end:
        return 0, 0
    candidates = chains.get(data[current:current + 3])
    if not candidates:
        return 0, 0
    _, maximum_length = _copy_token_help(current - start)
    limit = min(maximum_length, end - current)
    best_length, best_candidate = 0, 0
    for candidate in reversed(candidates[-_MAX_CANDIDATES:]):
        length = 3
        while length < limit and data[candidate + length] == data[current + length]:
            length += 1
        if length > best_length:
            best_length, best_candidate = length, candidate
            if length == limit:
                break
    return current - best_candidate, best_length


def _raw_chunk(data: bytes, start: int, end: int) -> bytes:
    """An uncompressed chunk: always 4096 bytes, zero-padded ([MS-OVBA] "Compressing a RawChunk")."""
    header = (CHUNK_SIZE - 1) | (_CHUNK_SIGNATURE << 12)
    return header.to_bytes(2, "little") + data[start:end].ljust(CHUNK_SIZE, b"\x00")


def decompress(container: bytes) -> bytes:
    """Decompress an MS-OVBA CompressedContainer ([MS-OVBA] "Decompression Algorithm")."""
    if not container or container[0] != _SIGNATURE:
        raise OvbaError("not an MS-OVBA compressed container (first byte must be 0x01)")
    out = bytearray()
    position = 1
    while position < len(container):
        if position + 2 > len(container):
            raise OvbaError(f"truncated chunk header at byte {position}")
        header = int.from_bytes(container[position:position + 2], "little")
        if (header >> 12) & 0b111 != _CHUNK_SIGNATURE:
            raise OvbaError(f"bad chunk signature at byte {position}")
        chunk_end = min(len(container), position + (header & 0x0FFF) + 3)
        position += 2
        if header & 0x8000:
            _decompress_tokens(container, position, chunk_end, out)
        else:
            out += container[position:position + CHUNK_SIZE]
            chunk_end = position + CHUNK_SIZE
        position = chunk_end
    return bytes(out)


def _decompress_tokens(container: bytes, position: int, chunk_end: int, out: bytearray) -> None:
    """Append the token sequences of one compressed chunk to ``out``."""
    chunk_start = len(out)
    while position < chunk_end:
        flags = container[position]
        position += 1
        for bit in range(8):
            if position >= chunk_end:
                break
            if not flags >> bit & 1:
                out.append(container[position])
                position += 1
                continue
            if position + 2 > chunk_end:
                raise OvbaError(f"truncated copy token at byte {position}")
            token = int.from_bytes(container[position:position + 2], "little")
            position += 2
            bit_count, _ = _copy_token_help(len(out) - chunk_start)
            length = (token & (0xFFFF >> bit_count)) + 3
            offset = (token >> (16 - bit_count)) + 1
            source = len(out) - offset
            if source < chunk_start:
                raise OvbaError(f"copy token reaches before its chunk at byte {position - 2}")
            for index in range(length):
                out.append(out[source + index])
