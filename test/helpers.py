"""Small builders shared by the tests."""
from auv_fsmc.core.nav import NavState


def nav(t=0.0, x=0.0, y=0.0, z=0.0, psi=0.0, u=0.0, v=0.0, w=0.0, r=0.0, phi=0.0, theta=0.0, p=0.0, q=0.0):
    return NavState(t, x, y, z, phi, theta, psi, u, v, w, p, q, r)


def chunk_offsets(path):
    """(offset, length, message count) of every chunk, from the intact file's summary."""
    from mcap.reader import make_reader
    from mcap.stream_reader import breakup_chunk
    from mcap.records import Chunk, Message
    from mcap.data_stream import ReadDataStream
    import io
    data = path.read_bytes()
    with open(path, "rb") as f:
        idx = make_reader(f).get_summary().chunk_indexes
    out = []
    for ci in idx:
        st = ReadDataStream(io.BytesIO(data[ci.chunk_start_offset + 9:ci.chunk_start_offset + ci.chunk_length]))
        n = sum(isinstance(r, Message) for r in breakup_chunk(Chunk.read(st)))
        out.append((ci.chunk_start_offset, ci.chunk_length, n))
    return out


def chunk_data(path):
    """(start, end) byte range of every chunk's compressed records, from the intact file's summary:
    where a test corrupts a chunk, found from the file's own structure (a fixed offset of a fresh,
    timing-dependent recording may land anywhere)."""
    from mcap.reader import make_reader
    with open(path, "rb") as f:
        idx = make_reader(f).get_summary().chunk_indexes
    return [(ci.chunk_start_offset + ci.chunk_length - ci.compressed_size, ci.chunk_start_offset + ci.chunk_length)
            for ci in idx]
