"""Hostile MCAP files whose cost would be far beyond their size: a few kilobytes of compressed zeros
that claim gigabytes, an lz4 chunk that expands past its claim, fake record openings throughout a
file. Each is refused by the record's own length fields, before anything is decompressed."""
import struct

import lz4.frame
import zstandard

from auv_fsmc.recording.reader import MAGIC, BagStream


def _record(op, content):
    return bytes([op]) + struct.pack("<Q", len(content)) + content


def _chunk(uncompressed, data, compression):
    c = compression.encode()
    return struct.pack("<QQQI", 0, 0, uncompressed, 0) + struct.pack("<I", len(c)) + c + \
        struct.pack("<Q", len(data)) + data


def _file(tmp_path, name, *records):
    p = tmp_path / name
    p.write_bytes(MAGIC + _record(0x01, struct.pack("<I", 4) + b"ros2" + struct.pack("<I", 0)) + b"".join(records))
    return p


def test_a_zstd_chunk_of_zeros_claiming_gigabytes_is_skipped_unopened(tmp_path):
    zeros = zstandard.ZstdCompressor(level=19).compress(b"\x00" * (64 << 20))     # 64 MiB of zeros
    assert len(zeros) < 4096
    p = _file(tmp_path, "zeros.mcap", _record(0x06, _chunk(64 << 20, zeros, "zstd")))
    st = BagStream(p)
    try:
        list(st)
    except Exception:
        pass
    assert st.skipped and "claims 67108864 bytes" in st.skipped[0]


def test_an_lz4_chunk_that_expands_past_its_claim_is_refused(tmp_path):
    data = lz4.frame.compress(b"\x00" * (8 << 20))
    p = _file(tmp_path, "lz4.mcap", _record(0x06, _chunk(1000, data, "lz4")))
    st = BagStream(p)
    try:
        list(st)
    except Exception:
        pass
    assert st.skipped and "lz4" in st.skipped[0]


def test_fake_chunk_openings_are_disproved_by_their_headers(tmp_path, monkeypatch):
    """A damaged length field makes the reader look for the next record that parses whole; 200 fake
    chunk openings each claiming the rest of the file are disproved from their first bytes."""
    import auv_fsmc.recording.reader as R
    opened = []
    real = R._parse
    monkeypatch.setattr(R, "_parse", lambda op, content: opened.append(len(content)) or real(op, content))
    fake = b"".join(bytes([0x06]) + struct.pack("<Q", 1 << 20) + b"\x00" * 50 for _ in range(200))
    p = _file(tmp_path, "fakes.mcap", bytes([0x06]) + struct.pack("<Q", 1 << 40), fake + b"\x00" * (2 << 20))
    st = BagStream(p)
    try:
        list(st)
    except Exception:
        pass
    assert st.truncated
    assert sum(opened) < 1 << 20          # no fake opening's claimed 10 MiB was read and parsed
