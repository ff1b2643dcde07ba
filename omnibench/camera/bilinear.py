"""``cv2.remap`` of 8-bit BGR images with fixed-point maps, bit for bit, in a compiled vector loop.

``docs/reconstructions.md#lens-model`` (the dual-fisheye -> ERP resampling every detector's front end
runs, [P] Sec. II-C); speed: ``docs/gmm.md``. :class:`FixedPointRemap` returns exactly
``cv2.remap(src, map1, map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)`` (border
value 0) for ``uint8`` three-channel images and the fixed-point maps of
``cv2.convertMaps(..., cv2.CV_16SC2)``, with OpenCV's own arithmetic:

* ``map1`` holds the integer source pixel ``(x, y)`` of each output pixel, ``map2`` the
  fraction code ``32 f_y + f_x`` (5 bits each, ``INTER_BITS``);
* the bilinear weights are ``(32 - f_x)(32 - f_y)``, ``f_x (32 - f_y)``, ``(32 - f_x) f_y``
  and ``f_x f_y`` (summing to 1024; OpenCV's 15-bit table holds 32 times these exact
  integers), and each channel is ``(Σ w p + 512) >> 10``, the round-half-up of the exact
  bilinear value;
* a neighbour outside the source image contributes 0 (``BORDER_CONSTANT``).

The output pixels whose four neighbours lie inside the image run through one loop
written in LLVM IR and compiled once per process with llvmlite (numba's own compiler
back end) for the host CPU: eight pixels per step, the four neighbours of each read as
32-bit words straight from the interleaved source, the weights and sums in 32-bit vector
lanes, and each result written as one 32-bit word (its fourth byte is overwritten by the
next pixel; the output buffer has slack for the last). The other pixels (outside or on
the image's last row or column, and the last ``n mod 8``) take the general formula in a
numba loop afterwards. This is about a third cheaper than OpenCV's remap on the
benchmark machine (``benchmarks/test_bench_camera.py``); ``tests/camera/test_bilinear.py``
checks equality with ``cv2.remap`` on random maps and on the front end's.

If the loop cannot be compiled (an llvmlite without the IR features used here),
:func:`compiled_loop` returns None and :class:`FixedPointRemap` calls ``cv2.remap``: the
same bytes, at OpenCV's speed. :func:`unavailable_reason` says why; a run writes it into its
manifest and prints a warning, since the timing tables then measure ``cv2.remap``.
"""

from __future__ import annotations

import ctypes
import functools
import sys
from typing import Any

import cv2
import numpy as np
from numba import njit

#: Pixels per step of the compiled loop (one AVX2 register of 32-bit lanes).
LANES = 8
#: Bytes of slack after an output image for the compiled loop's last 32-bit store.
OUTPUT_SLACK = 4
_CHANNELS = 3


def _splat(value: int) -> str:
    return "<" + ", ".join(f"i32 {value}" for _ in range(LANES)) + ">"


def _loop_ir() -> str:
    """The LLVM IR of ``remap_bgr(src, offsets, codes, dst, n, row_bytes)`` (``n`` a multiple of 8, > 0)."""
    v = f"<{LANES} x i32>"
    true = "<" + ", ".join("i1 true" for _ in range(LANES)) + ">"
    gather = f"@llvm.masked.gather.v{LANES}i32.v{LANES}p0"
    body = [
        "  %op = getelementptr inbounds i32, ptr %off, i64 %i",
        f"  %o = load {v}, ptr %op, align 4",
        "  %cp = getelementptr inbounds i16, ptr %code, i64 %i",
        f"  %c16 = load <{LANES} x i16>, ptr %cp, align 2",
        f"  %c = zext <{LANES} x i16> %c16 to {v}",
        f"  %fx = and {v} %c, {_splat(31)}",
        f"  %fy = lshr {v} %c, {_splat(5)}",
        f"  %gx = sub {v} {_splat(32)}, %fx",
        f"  %gy = sub {v} {_splat(32)}, %fy",
        f"  %w00 = mul {v} %gx, %gy",
        f"  %w01 = mul {v} %fx, %gy",
        f"  %w10 = mul {v} %gx, %fy",
        f"  %w11 = mul {v} %fx, %fy",
        f"  %o64 = zext {v} %o to <{LANES} x i64>",
        f"  %a00 = getelementptr i8, ptr %src, <{LANES} x i64> %o64",
        f"  %a01 = getelementptr i8, <{LANES} x ptr> %a00, i64 3",
        f"  %a10 = getelementptr i8, <{LANES} x ptr> %a00, <{LANES} x i64> %rowv",
        f"  %a11 = getelementptr i8, <{LANES} x ptr> %a10, i64 3",
    ]
    for n in ("00", "01", "10", "11"):
        body.append(f"  %p{n} = call {v} {gather}(<{LANES} x ptr> %a{n}, i32 1, <{LANES} x i1> {true}, {v} poison)")
    for k, shift in enumerate((0, 8, 16)):
        for n in ("00", "01", "10", "11"):
            word = f"%p{n}"
            if shift:
                body.append(f"  %s{k}{n} = lshr {v} %p{n}, {_splat(shift)}")
                word = f"%s{k}{n}"
            body.append(f"  %b{k}{n} = and {v} {word}, {_splat(255)}")
            body.append(f"  %m{k}{n} = mul {v} %b{k}{n}, %w{n}")
        body += [
            f"  %t{k}a = add {v} %m{k}00, %m{k}01",
            f"  %t{k}b = add {v} %m{k}10, %m{k}11",
            f"  %t{k}c = add {v} %t{k}a, %t{k}b",
            f"  %t{k}d = add {v} %t{k}c, {_splat(512)}",
            f"  %r{k} = lshr {v} %t{k}d, {_splat(10)}",
        ]
    body += [
        f"  %g8 = shl {v} %r1, {_splat(8)}",
        f"  %r16 = shl {v} %r2, {_splat(16)}",
        f"  %bg = or {v} %r0, %g8",
        f"  %bgr = or {v} %bg, %r16",
    ]
    for j in range(LANES):
        body += [
            f"  %e{j} = extractelement {v} %bgr, i64 {j}",
            f"  %x{j} = add i64 %i, {j}",
            f"  %y{j} = mul i64 %x{j}, {_CHANNELS}",
            f"  %d{j} = getelementptr i8, ptr %dst, i64 %y{j}",
            f"  store i32 %e{j}, ptr %d{j}, align 1",
        ]
    return "\n".join([
        f"declare {v} {gather}(<{LANES} x ptr>, i32 immarg, <{LANES} x i1>, {v})",
        "",
        "define void @remap_bgr(ptr noalias %src, ptr noalias %off, ptr noalias %code, ptr noalias %dst, "
        "i64 %n, i64 %row) {",
        "entry:",
        f"  %rowi = insertelement <{LANES} x i64> poison, i64 %row, i64 0",
        f"  %rowv = shufflevector <{LANES} x i64> %rowi, <{LANES} x i64> poison, <{LANES} x i32> zeroinitializer",
        "  br label %loop",
        "loop:",
        "  %i = phi i64 [0, %entry], [%next, %loop]",
        *body,
        f"  %next = add i64 %i, {LANES}",
        "  %done = icmp uge i64 %next, %n",
        "  br i1 %done, label %exit, label %loop",
        "exit:",
        "  ret void",
        "}",
    ])


_LOOP_TYPE = ctypes.CFUNCTYPE(None, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p, ctypes.c_void_p,
                              ctypes.c_int64, ctypes.c_int64)


@functools.cache
def _built_loop() -> tuple[Any, str | None]:
    """The compiled loop and None, or None and why it could not be built (built once per process)."""
    if sys.byteorder != "little":
        return None, "this machine is big-endian and the loop reads pixels as little-endian words"
    try:
        import llvmlite.binding as llvm

        llvm.initialize_native_target()
        llvm.initialize_native_asmprinter()
        machine = llvm.Target.from_default_triple().create_target_machine(
            cpu=llvm.get_host_cpu_name(), features=llvm.get_host_cpu_features().flatten(), opt=3)
        module = llvm.parse_assembly(_loop_ir())
        module.verify()
        engine = llvm.create_mcjit_compiler(module, machine)
        engine.finalize_object()
        loop = _LOOP_TYPE(engine.get_function_address("remap_bgr"))
    except Exception as error:  # noqa: BLE001 - any failure means: use cv2.remap (the same result)
        return None, f"llvmlite could not build it ({type(error).__name__}: {error})"
    loop.engine = engine  # keeps the machine code alive with the function
    return loop, None


def compiled_loop():
    """The compiled ``remap_bgr`` loop (a ctypes function, GIL released), or None if it cannot be built here.

    None on big-endian machines too: the loop reads a pixel's bytes as a little-endian word.
    """
    return _built_loop()[0]


def unavailable_reason() -> str | None:
    """Why :func:`compiled_loop` is None on this machine, or None when the loop is built.

    The results are the same either way; the timing is not (the front end then runs at ``cv2.remap``'s
    speed), so a run records this in its manifest and warns about it.
    """
    return _built_loop()[1]


@njit(cache=True, nogil=True, boundscheck=False)
def _general_pixels(src, height, width, xs, ys, codes, index, dst):
    """OpenCV's bilinear formula with zero outside the image, for the listed output pixels."""
    for j in range(index.shape[0]):
        x, y, code = np.int64(xs[j]), np.int64(ys[j]), np.int64(codes[j])
        fx, fy = code & 31, code >> 5
        weights = ((32 - fx) * (32 - fy), fx * (32 - fy), (32 - fx) * fy, fx * fy)
        out = 3 * np.int64(index[j])
        for k in range(3):
            total = np.int64(0)
            for n in range(4):
                sx, sy = x + (n & 1), y + (n >> 1)
                if 0 <= sx < width and 0 <= sy < height:
                    total += np.int64(src[3 * (sy * width + sx) + k]) * weights[n]
            dst[out + k] = np.uint8((total + 512) >> 10)


class FixedPointRemap:
    """``cv2.remap`` (``INTER_LINEAR``, ``BORDER_CONSTANT`` 0) of ``uint8`` BGR images with fixed maps.

    Parameters
    ----------
    map1 : ndarray
        ``(H_out, W_out, 2)`` ``int16`` source pixels (``CV_16SC2``).
    map2 : ndarray
        ``(H_out, W_out)`` ``uint16`` fraction codes (``CV_16UC1``).
    source_shape : tuple of int
        ``(H, W)`` of the source images.
    """

    def __init__(self, map1: np.ndarray, map2: np.ndarray, source_shape: tuple[int, int]) -> None:
        self.map1, self.map2 = map1, map2
        self.source_shape = (int(source_shape[0]), int(source_shape[1]))
        self.output_shape = (map1.shape[0], map1.shape[1], _CHANNELS)
        height, width = self.source_shape
        row = _CHANNELS * width
        xs = map1[..., 0].astype(np.int64).ravel()
        ys = map1[..., 1].astype(np.int64).ravel()
        codes = (map2.astype(np.int64) & 1023).ravel()
        offsets = _CHANNELS * (ys * width + xs)
        # All four neighbours inside, and the 32-bit read of the lower right one ends inside too.
        inside = (xs >= 0) & (ys >= 0) & (xs <= width - 2) & (ys <= height - 2) & (offsets + row + 6 < row * height)
        pixels = xs.size
        self._vector_pixels = pixels - pixels % LANES
        inside[self._vector_pixels:] = False
        self._offsets = np.where(inside, offsets, 0)[: self._vector_pixels].astype(np.int32)
        self._codes = np.where(inside, codes, 0)[: self._vector_pixels].astype(np.uint16)
        general = np.flatnonzero(~inside)
        self._general = (xs[general].astype(np.int32), ys[general].astype(np.int32),
                         codes[general].astype(np.uint16), general.astype(np.int64))
        self._row = row

    def __call__(self, src: np.ndarray) -> np.ndarray:
        """Return the remapped image, a new ``(H_out, W_out, 3)`` ``uint8`` array (read the class docstring)."""
        loop = compiled_loop()
        if (loop is None or src.dtype != np.uint8 or src.shape != (*self.source_shape, _CHANNELS)
                or src.size < 16):
            return cv2.remap(src, self.map1, self.map2, cv2.INTER_LINEAR, borderMode=cv2.BORDER_CONSTANT)
        src = np.ascontiguousarray(src)
        flat = np.empty(int(np.prod(self.output_shape)) + OUTPUT_SLACK, np.uint8)
        if self._vector_pixels:
            loop(src.ctypes.data, self._offsets.ctypes.data, self._codes.ctypes.data, flat.ctypes.data,
                 self._vector_pixels, self._row)
        _general_pixels(src.reshape(-1), self.source_shape[0], self.source_shape[1], *self._general, flat)
        return flat[: flat.size - OUTPUT_SLACK].reshape(self.output_shape)
