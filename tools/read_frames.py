#!/usr/bin/env python3
"""Read a pdimpact frames file (RUN_DIR/frames.bin, format version 1; docs/FRAMES.md). numpy only.

    python3 tools/read_frames.py RUN_DIR            # prints a summary of the frames
    python3 tools/read_frames.py RUN_DIR --frame 7  # and the grids' maxima of frame 7

As a module:

    from read_frames import read_frames
    f = read_frames("out/lam45-100")
    f.times_s                    # (N,) simulated time of each frame (s)
    f.samples["damage.top_area_mm2"]   # (N,) one column of the time series
    grids = f.grids(7)           # {"top": 2-D array (row 0 = bottom), "bottom": ..., "edge": ...,
                                 #  "cross_section": ..., "delamination_0": ...}, float32, NaN = no node
"""

import json
import struct
import sys
import zlib

import numpy as np

MAGIC = b"PDIFRAME"
END = b"PDIFEND."
VERSION = 1


class FramesError(Exception):
    """The file is not a readable frames file (the message names it)."""


class Frames:
    """A frames file read into memory; grids are inflated on request."""

    def __init__(self, path):
        self.path = path
        with open(path, "rb") as fh:
            data = fh.read()
        if len(data) < 16 or data[:8] != MAGIC:
            raise FramesError(f"{path}: not a pdimpact frames file")
        version, hlen = struct.unpack_from("<II", data, 8)
        if version != VERSION:
            raise FramesError(f"{path}: format version {version}, this reader reads {VERSION}")
        if len(data) < 16 + hlen or data[-8:] != END:
            raise FramesError(f"{path}: the file is truncated")
        self.header = json.loads(data[16 : 16 + hlen])
        self.layouts = self.header["grids"]
        columns = self.header["sample_columns"]
        n = self.header["frames"]
        delams = len(self.layouts) - 4
        row = np.dtype(
            [("step", "<u8"), ("time_s", "<f8"), ("finished", "u1")]
            + [(f"delamination_mm2_{k}", "<f8") for k in range(delams)]
            + [(c, "<f8") for c in columns]
            + [("offset", "<u8"), ("length", "<u4")]
        )
        table = np.frombuffer(data, dtype=row, count=n, offset=16 + hlen)
        self.table = table
        self.steps = table["step"].copy()
        self.times_s = table["time_s"].copy()
        self.finished = table["finished"].astype(bool)
        self.delamination_mm2 = np.stack(
            [table[f"delamination_mm2_{k}"] for k in range(delams)], axis=-1
        ) if delams else np.zeros((n, 0))
        self.samples = {c: table[c].copy() for c in columns}
        self.key_every = self.header["key_every"]
        self._data = data
        self._cells = [g["width"] * g["height"] for g in self.layouts]

    def __len__(self):
        return len(self.times_s)

    def _words(self, i):
        off, length = int(self.table["offset"][i]), int(self.table["length"][i])
        raw = np.frombuffer(zlib.decompress(self._data[off : off + length]), dtype=np.uint8)
        # Byte planes: all first (least significant) bytes, then all second bytes, ...
        planes = raw.reshape(4, -1).astype(np.uint32)
        return planes[0] | (planes[1] << 8) | (planes[2] << 16) | (planes[3] << 24)

    def grids(self, i):
        """The grids of frame i: name -> float32 array of shape (height, width), row 0 at the bottom."""
        if not 0 <= i < len(self):
            raise IndexError(f"frame {i} of {len(self)}")
        key = i - i % self.key_every
        bits = self._words(key)
        for k in range(key + 1, i + 1):
            bits ^= self._words(k)
        values = bits.view(np.float32)
        out, at = {}, 0
        for g, n in zip(self.layouts, self._cells):
            out[g["name"]] = values[at : at + n].reshape(g["height"], g["width"]).copy()
            at += n
        return out


def read_frames(run_dir):
    """Open RUN_DIR/frames.bin (or a path to the file itself)."""
    path = run_dir if str(run_dir).endswith(".bin") else f"{run_dir}/frames.bin"
    return Frames(path)


def main(argv):
    if not argv or argv[0] in ("-h", "--help"):
        print(__doc__)
        return 0
    try:
        f = read_frames(argv[0])
    except (OSError, FramesError) as e:
        print(f"error: {e}", file=sys.stderr)
        return 2
    print(f"{f.path}: {len(f)} frames, t = {f.times_s[0]*1e6:.3f} .. {f.times_s[-1]*1e6:.3f} us")
    for g in f.layouts:
        print(f"  {g['name']:16} {g['width']} x {g['height']}")
    if "--frame" in argv:
        i = int(argv[argv.index("--frame") + 1])
        for name, g in f.grids(i).items():
            print(f"  frame {i} {name:16} max {np.nanmax(g) if np.isfinite(g).any() else float('nan'):.4f}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
