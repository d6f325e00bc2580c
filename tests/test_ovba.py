"""MS-OVBA compression, the compound-file writer and vbaProject.bin, checked against
independent readers: oletools (olevba's decompressor and VBA_Parser) and olefile, and
against streams Office wrote (the vbaProject.bin inside xlwings's quickstart_standalone.xlsm).
"""

import io
import os
import random
import zipfile
from pathlib import Path

import olefile
import pytest
import xlwings
from oletools.olevba import VBA_Parser, decompress_stream

from addin.build import cfb
from addin.build import ovba
from addin.build import vbaproject

XLWINGS_DIR = Path(xlwings.__file__).parent
XLWINGS_BAS = (XLWINGS_DIR / "xlwings.bas").read_text(encoding="cp1252")
DICTIONARY_CLS = (XLWINGS_DIR / "addin" / "Dictionary.cls").read_text(encoding="cp1252")


def _samples():
    rng = random.Random(4)
    return {
        "empty": b"",
        "one byte": b"a",
        "spec example": b"#aaabcdefaaaaghijaaaaaklaaamnopqaaaaaaaaaaaarstuvwxyzaaa",
        "exactly one chunk": bytes(rng.choice(b"abc \r\n") for _ in range(4096)),
        "one chunk and a byte": bytes(rng.choice(b"abc \r\n") for _ in range(4097)),
        "long run": b"x" * 20000,
        "incompressible": bytes(rng.getrandbits(8) for _ in range(9000)),
        "xlwings.bas": XLWINGS_BAS.encode("cp1252"),
        "Dictionary.cls": DICTIONARY_CLS.encode("cp1252"),
    }


@pytest.mark.parametrize("name", list(_samples()))
def test_compressed_data_decompresses_with_olevba(name):
    data = _samples()[name]
    container = ovba.compress(data)
    assert container[0] == 1
    if data:  # olevba rejects the empty container (a lone signature byte)
        assert bytes(decompress_stream(bytearray(container))) == data
    assert ovba.decompress(container) == data


def test_long_modules_compress_and_every_chunk_fits():
    data = _samples()["xlwings.bas"]
    container = ovba.compress(data)
    assert len(container) < len(data) / 2
    position, chunks = 1, 0
    while position < len(container):
        header = int.from_bytes(container[position:position + 2], "little")
        assert header >> 12 & 0b111 == 0b011
        assert header & 0x8000, "text chunks should be compressed"
        position += (header & 0x0FFF) + 3
        chunks += 1
    assert position == len(container)
    assert chunks == -(-len(data) // 4096)


def test_incompressible_data_uses_raw_chunks():
    data = _samples()["incompressible"][:4096]
    container = ovba.compress(data)
    assert len(container) == 1 + 2 + 4096
    assert int.from_bytes(container[1:3], "little") & 0x8000 == 0


def _office_vba_project():
    with zipfile.ZipFile(XLWINGS_DIR / "quickstart_standalone.xlsm") as book:
        return olefile.OleFileIO(io.BytesIO(book.read("xl/vbaProject.bin")))


def test_decompressor_reads_what_office_compressed():
    office = _office_vba_project()
    raw = office.openstream("VBA/dir").read()
    assert ovba.decompress(raw) == bytes(decompress_stream(bytearray(raw)))


def test_decompressor_names_the_problem():
    with pytest.raises(ovba.OvbaError, match="first byte must be 0x01"):
        ovba.decompress(b"\x02abc")
    with pytest.raises(ovba.OvbaError, match="chunk signature"):
        ovba.decompress(b"\x01\x00\x00")


def test_compound_file_streams_read_back_with_olefile():
    rng = random.Random(7)
    streams = {"PROJECT": b"ID=1\r\n", "VBA/dir": os.urandom(1273), "VBA/exactly_cutoff": b"c" * 4096,
               "VBA/just_under": b"u" * 4095, "VBA/big": bytes(rng.getrandbits(8) for _ in range(200_000)),
               "VBA/empty": b"", "Other/deeper/leaf": b"leaf"}
    streams.update({f"VBA/Sheet{i}": bytes([i]) * (37 * i + 1) for i in range(1, 20)})
    data = cfb.write_compound_file(streams)
    assert len(data) % 512 == 0
    ole = olefile.OleFileIO(io.BytesIO(data), raise_defects=olefile.DEFECT_INCORRECT)
    found = {"/".join(path) for path in ole.listdir()}
    assert found == set(streams)
    for path, content in streams.items():
        assert ole.openstream(path).read() == content, path
    assert cfb.write_compound_file(streams) == data, "the writer must be deterministic"


def test_compound_file_rejects_bad_paths():
    with pytest.raises(cfb.CfbError, match="1 to 31 characters"):
        cfb.write_compound_file({"VBA/" + "x" * 32: b""})
    with pytest.raises(cfb.CfbError, match="duplicate"):
        cfb.write_compound_file({"VBA/a": b"", "VBA/A": b""})
    with pytest.raises(cfb.CfbError, match="is a stream"):
        cfb.write_compound_file({"VBA": b"", "VBA/a": b""})


def _modules():
    return [
        vbaproject.document_module("ThisWorkbook", vbaproject.WORKBOOK_BASE),
        vbaproject.document_module("Sheet1", vbaproject.WORKSHEET_BASE),
        vbaproject.standard_module(XLWINGS_BAS),
        vbaproject.class_module(DICTIONARY_CLS),
        vbaproject.standard_module('Attribute VB_Name = "Short"\nSub Hello()\n    MsgBox "hi"\nEnd Sub\n'),
    ]


def test_olevba_extracts_every_module_exactly():
    modules = _modules()
    data = vbaproject.build_vba_project("SuspensionKinematics", modules)
    parser = VBA_Parser("vbaProject.bin", data=data)
    extracted = {Path(vba_name).stem: code for _, _, vba_name, code in parser.extract_macros()}
    assert set(extracted) == {m.name for m in modules}
    for module in modules:
        assert extracted[module.name] == module.source, module.name


def test_class_module_is_stored_as_office_stores_it():
    """Office stored xlwings's Dictionary class with these attribute lines."""
    with zipfile.ZipFile(XLWINGS_DIR / "quickstart_standalone.xlsm") as book:
        parser = VBA_Parser("vbaProject.bin", data=book.read("xl/vbaProject.bin"))
    office_source = {Path(name).stem: code for _, _, name, code in parser.extract_macros()}["Dictionary"]
    office_source = office_source.encode("cp1252")
    ours = vbaproject.class_module(DICTIONARY_CLS).source.encode("cp1252")
    assert ours.split(b"\r\n")[:9] == office_source.split(b"\r\n")[:9]
    assert len(ours) == len(office_source)  # the VBA editor only re-cased some keywords


def _decrypt(hex_text, project_id):
    """[MS-OVBA] 2.4.3.3 data decryption (independent of the encrypter under test)."""
    raw = bytes.fromhex(hex_text)
    seed, version, key = raw[0], raw[0] ^ raw[1], raw[0] ^ raw[2]
    assert version == 2
    assert key == sum(project_id.encode()) & 0xFF
    plain, unencrypted_1, encrypted_1, encrypted_2 = [], key, raw[2], raw[1]
    for byte in raw[3:]:
        value = byte ^ ((encrypted_2 + unencrypted_1) & 0xFF)
        plain.append(value)
        encrypted_2, encrypted_1, unencrypted_1 = encrypted_1, byte, value
    rest = bytes(plain[(seed & 6) // 2:])
    length = int.from_bytes(rest[:4], "little")
    assert len(rest) == 4 + length
    return rest[4:]


def test_project_stream_declares_modules_and_an_unprotected_visible_project():
    modules = _modules()
    ole = olefile.OleFileIO(io.BytesIO(vbaproject.build_vba_project("SuspensionKinematics", modules)))
    text = ole.openstream("PROJECT").read().decode("cp1252")
    properties = dict(line.split("=", 1) for line in text.split("\r\n") if "=" in line and not line.startswith("&H"))
    assert 'Name="SuspensionKinematics"' in text
    for line in ["Document=ThisWorkbook/&H00000000", "Document=Sheet1/&H00000000", "Module=xlwings",
                 "Class=Dictionary", "Module=Short"]:
        assert line in text.split("\r\n")
    project_id = properties["ID"].strip('"')
    assert _decrypt(properties["CMG"].strip('"'), project_id) == bytes(4)
    assert _decrypt(properties["DPB"].strip('"'), project_id) == b"\x00"
    assert _decrypt(properties["GC"].strip('"'), project_id) == b"\xff"
    assert ole.openstream("VBA/_VBA_PROJECT").read() == b"\xcc\x61\xff\xff\x00\x00\x00"


def test_decrypter_agrees_with_office():
    """The test's decrypter reads the values Office wrote, so it is a fair judge."""
    text = _office_vba_project().openstream("PROJECT").read().decode("cp1252")
    properties = dict(line.split("=", 1) for line in text.split("\r\n") if "=" in line)
    project_id = properties["ID"].strip('"')
    assert _decrypt(properties["GC"].strip('"'), project_id) == b"\xff"
    assert _decrypt(properties["DPB"].strip('"'), project_id) == b"\x00"


def test_bad_modules_are_refused_with_the_reason():
    good = vbaproject.standard_module('Attribute VB_Name = "A"\n')
    with pytest.raises(vbaproject.VbaProjectError, match="two modules are named A"):
        vbaproject.build_vba_project("P", [good, good])
    with pytest.raises(vbaproject.VbaProjectError, match="Attribute VB_Name"):
        vbaproject.standard_module("Sub X()\nEnd Sub\n")
    with pytest.raises(vbaproject.VbaProjectError, match="code page 1252"):
        vbaproject.build_vba_project("P", [vbaproject.standard_module('Attribute VB_Name = "B"\n\' \u2192\n')])
    with pytest.raises(vbaproject.VbaProjectError, match="not a VBA identifier"):
        vbaproject.build_vba_project("my project", [good])
