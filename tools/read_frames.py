#!/usr/bin/env python3
"""Read a pdimpact frames file (RUN_DIR/frames.bin, format version 1; docs/FRAMES.md). numpy only.

    python3 tools/read_frames.py RUN_DIR              # a summary of the frames
    python3 tools/read_frames.py RUN_DIR --frame 7    # and the grids' maxima of frame 7 (-1: the last)

As a module:

    from read_frames import read_frames
    f = read_frames("out/lam45-100")
    len(f), f.times_s            # number of frames; (N,) simulated time of each frame (s)
    f.samples["damage.top_area_mm2"]   # (N,) one column of the time series
    grids = f.grids(7)           # {"top": 2-D array (row 0 = bottom), "bottom": ..., "edge": ...,
                                 #  "cross_section": ..., "delamination_0": ...}, float32, NaN = no node
    f.grids(-1)                  # the last frame (negative indices count from the end)
    for i, grids in enumerate(f):    # every frame in order, each record inflated once
        ...

The file is read on demand: opening it reads the header, the frame table and the end marker and checks
that the records fill the file exactly up to the marker; a frame's records are read when asked for.
Every problem raises FramesError with a message that names the file (and the frame).
"""

import argparse
import json
import os
import stat
import struct
import sys
import zlib

import numpy as np

MAGIC = b"PDIFRAME"
END = b"PDIFEND."
VERSION = 1
# The largest JSON header accepted (a paper plate's is under 2 kB).
MAX_HEADER = 1 << 20


class FramesError(Exception):
    """The file is not a readable frames file (the message names it)."""


class Frames:
    """A frames file whose header and table are read and checked; grids are read on request."""

    def __init__(self, path):
        self.path = str(path)
        try:
            st = os.stat(self.path)
        except OSError as e:
            raise FramesError(f"{self.path}: {e.strerror}") from None
        if not stat.S_ISREG(st.st_mode):
            raise FramesError(f"{self.path}: not a regular file (a frames file is never a FIFO, a device or a folder)")
        size = st.st_size
        self._fh = open(self.path, "rb")
        start = self._read(0, min(size, 16))
        if len(start) < 8 or start[:8] != MAGIC:
            raise self._error(f"not a pdimpact frames file (it does not start with {MAGIC.decode()!r})")
        if size < 16:
            raise self._truncated(16, size)
        version, hlen = struct.unpack_from("<II", start, 8)
        if version != VERSION:
            raise self._error(f"frames format version {version}; this reader reads version {VERSION}")
        if hlen > MAX_HEADER:
            raise self._error(f"the header is damaged (it claims {hlen} bytes; a frames header is a few kB)")
        if 16 + hlen > size:
            raise self._truncated(16 + hlen, size)
        try:
            self.header = json.loads(self._read(16, hlen))
            self.layouts = self.header["grids"]
            columns = self.header["sample_columns"]
            n = int(self.header["frames"])
            self.key_every = int(self.header["key_every"])
        except (ValueError, KeyError, TypeError) as e:
            raise self._error(f"the header is damaged ({e})") from None
        if len(self.layouts) < 4 or self.key_every <= 0:
            raise self._error("the header does not describe this version's frames")
        delams = len(self.layouts) - 4
        row = np.dtype(
            [("step", "<u8"), ("time_s", "<f8"), ("finished", "u1")]
            + [(f"delamination_mm2_{k}", "<f8") for k in range(delams)]
            + [(c, "<f8") for c in columns]
            + [("offset", "<u8"), ("length", "<u4")]
        )
        table_end = 16 + hlen + n * row.itemsize
        if n < 0 or table_end + len(END) > size:
            raise self._truncated(table_end + len(END), size)
        table = np.frombuffer(self._read(16 + hlen, n * row.itemsize), dtype=row, count=n)
        # The records follow the table one after the other, as the writer lays them out.
        ends = table_end + np.cumsum(table["length"].astype(np.uint64), dtype=np.uint64)
        starts = np.concatenate([[table_end], ends[:-1]]).astype(np.uint64) if n else ends
        wrong = np.nonzero(table["offset"] != starts)[0]
        if len(wrong):
            i = int(wrong[0])
            raise self._error(f"frame {i}'s record is at byte {int(table['offset'][i])}, "
                              f"not {int(starts[i])} where the one before it ends (damaged table)")
        records_end = int(ends[-1]) if n else table_end
        if records_end + len(END) > size:
            raise self._truncated(records_end + len(END), size)
        if self._read(records_end, len(END)) != END:
            raise self._error(f"no end marker after the last frame (at byte {records_end}): the file is damaged")
        if records_end + len(END) < size:
            raise self._error(f"{size - records_end - len(END)} bytes follow the end marker (at byte {records_end}): "
                              "the file was padded or appended to after it was written")
        self.table = table
        self.steps = table["step"].copy()
        self.times_s = table["time_s"].copy()
        self.finished = table["finished"].astype(bool)
        self.delamination_mm2 = (
            np.stack([table[f"delamination_mm2_{k}"] for k in range(delams)], axis=-1)
            if delams
            else np.zeros((n, 0))
        )
        self.samples = {c: table[c].copy() for c in columns}
        self._cells = [g["width"] * g["height"] for g in self.layouts]

    def _error(self, reason):
        return FramesError(f"{self.path}: {reason}")

    def _truncated(self, need, have):
        return self._error(f"the file is truncated: it has {have} bytes, its frames need {need} "
                           "(the run writing it was cut short, or it was copied in part)")

    def _read(self, offset, length):
        self._fh.seek(offset)
        return self._fh.read(length)

    def close(self):
        """Close the file (also done when the object is collected, or at the end of a `with`)."""
        self._fh.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()

    def __len__(self):
        return len(self.times_s)

    def _index(self, i):
        n = len(self)
        if not isinstance(i, (int, np.integer)) or isinstance(i, bool):
            raise TypeError(f"a frame index is an integer, not {type(i).__name__}")
        j = int(i) + n if i < 0 else int(i)
        if not 0 <= j < n:
            last = f"0 to {n - 1}, or -1 to -{n}" if n else "none"
            raise IndexError(f"{self.path}: there is no frame {i}: the file holds {n} (indices {last})")
        return j

    def _words(self, i):
        off, length = int(self.table["offset"][i]), int(self.table["length"][i])
        try:
            raw = zlib.decompress(self._read(off, length))
        except zlib.error as e:
            raise self._error(f"frame {i} is damaged ({e})") from None
        cells = sum(self._cells)
        if len(raw) != 4 * cells:
            raise self._error(f"frame {i} is damaged ({len(raw)} bytes of grids, {4 * cells} expected)")
        # Byte planes: all first (least significant) bytes, then all second bytes, ...
        planes = np.frombuffer(raw, dtype=np.uint8).reshape(4, -1).astype(np.uint32)
        return planes[0] | (planes[1] << 8) | (planes[2] << 16) | (planes[3] << 24)

    def _grids_of(self, bits):
        values = bits.view(np.float32)
        out, at = {}, 0
        for g, n in zip(self.layouts, self._cells):
            out[g["name"]] = values[at : at + n].reshape(g["height"], g["width"]).copy()
            at += n
        return out

    def grids(self, i):
        """The grids of frame i (negative: from the end): name -> float32 array (height, width), row 0 at
        the bottom. Inflates the records from frame i's key frame on (at most key_every)."""
        i = self._index(i)
        key = i - i % self.key_every
        bits = self._words(key)
        for k in range(key + 1, i + 1):
            bits ^= self._words(k)
        return self._grids_of(bits)

    def __getitem__(self, i):
        return self.grids(i)

    def __iter__(self):
        """The grids of every frame in order, each record inflated once."""
        bits = None
        for i in range(len(self)):
            words = self._words(i)
            bits = words if i % self.key_every == 0 else bits ^ words
            yield self._grids_of(bits)


def read_frames(run_dir):
    """Open RUN_DIR/frames.bin (or a path to the file itself)."""
    path = str(run_dir)
    if not path.endswith(".bin"):
        path = os.path.join(path, "frames.bin")
    return Frames(path)


def main(argv):
    parser = argparse.ArgumentParser(
        prog="read_frames.py",
        description="Summarise a pdimpact frames file (RUN_DIR/frames.bin).",
    )
    parser.add_argument("run_dir", help="a run folder, or the path of a frames.bin")
    parser.add_argument("--frame", type=int, help="also print the grids' maxima of this frame (-1: the last)")
    args = parser.parse_args(argv)
    try:
        f = read_frames(args.run_dir)
        print(f"{f.path}: {len(f)} frames, t = {f.times_s[0]*1e6:.3f} .. {f.times_s[-1]*1e6:.3f} us")
        for g in f.layouts:
            print(f"  {g['name']:16} {g['width']} x {g['height']}")
        if args.frame is not None:
            for name, g in f.grids(args.frame).items():
                top = np.nanmax(g) if np.isfinite(g).any() else float("nan")
                print(f"  frame {args.frame} {name:16} max {top:.4f}")
    except (FramesError, IndexError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
