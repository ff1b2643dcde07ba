"""The packed frame store of synthetic clips: noise-free frames compressed losslessly, sensor noise re-added on read.

Layout, measurements and the byte-identity argument: ``docs/frames.md``.
"""

from typing import TYPE_CHECKING

from omnibench._lazy import attach

if TYPE_CHECKING:  # the names attach() offers, for the type checker (tests/foundation/test_lazy_faces.py)
    from omnibench.clips.packed.layout import FORMAT_VERSION as FORMAT_VERSION
    from omnibench.clips.packed.layout import STORE_SUFFIX as STORE_SUFFIX
    from omnibench.clips.packed.noise import NoiseBank as NoiseBank
    from omnibench.clips.packed.noise import SensorFrame as SensorFrame
    from omnibench.clips.packed.reader import PackedReader as PackedReader
    from omnibench.clips.packed.writer import PackedWriter as PackedWriter
    from omnibench.clips.packed.writer import estimated_store_bytes as estimated_store_bytes
else:
    __all__, __getattr__, __dir__ = attach(
        __name__, noise="NoiseBank SensorFrame", layout="STORE_SUFFIX FORMAT_VERSION",
        writer="PackedWriter estimated_store_bytes", reader="PackedReader")
