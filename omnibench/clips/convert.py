"""Convert a clip's annotation to another format (``omnibench clips convert``).

The frames of a video or image folder are never re-encoded or copied: the written annotation points at
the source's video or image folder (native, MOT, CVAT) or names its images (COCO, YOLO, VOC). The frame
stores of synthetic clips (``frames.obf``, ``frames.npy``; ``docs/frames.md``) only omnibench reads: a
native annotation points at the store, and every other format gets the frames written as lossless PNG
images (``FRAME_FOLDERS``; the bytes the detectors see, frame 0 = ``000001.png``). What each format cannot
hold is lost, by design: MOT and CVAT keep boxes, ids, classes and ignore flags (MOT also
visibility), COCO keeps every object field, CVAT requires track ids, YOLO keeps boxes and classes only and
VOC boxes, classes, ignore (``difficult``) and partial visibility (``truncated``). CDnet label masks are
rewritten as native ``labels/%06d.png`` (frame 0 = ``000000.png``) when converting to
native; no writer is provided for the CDnet layout itself.
"""

from __future__ import annotations

from pathlib import Path

import cv2

from omnibench import storage
from omnibench.clips.formats.coco import write_coco
from omnibench.clips.formats.cvat import write_cvat
from omnibench.clips.formats.mot import write_mot
from omnibench.clips.formats.native import PARQUET_ROWS, SUFFIX, write_native
from omnibench.clips.formats.options import relative_path
from omnibench.clips.formats.voc import write_voc
from omnibench.clips.formats.yolo import write_yolo
from omnibench.clips.model import Clip
from omnibench.clips.sources import ArraySource, ImageFolderSource, ImageListSource, PackedSource, VideoSource
from omnibench.errors import OmnibenchError
from omnibench.outputs import OutputTarget

TARGETS: tuple[str, ...] = ("native", "mot", "coco", "cvat", "yolo", "voc")
#: Where the frames of a frame store are written, per target format, relative to the destination: the
#: sequence or dataset folder (MOT, YOLO, VOC), or beside the annotation file (COCO, CVAT: ``<stem>_frames``).
FRAME_FOLDERS: dict[str, str] = {"mot": "img1", "yolo": "images", "voc": "JPEGImages"}


def output_targets(clip: Clip, dst: str | Path, to: str) -> tuple[OutputTarget, ...]:
    """What :func:`convert_clip` writes for ``clip`` at ``dst`` as format ``to``: each file, and each folder it fills.

    A command claims them (:func:`omnibench.outputs.claim_outputs`) before converting. Only what the writer
    writes is named, not the folder ``dst`` of MOT, YOLO and VOC: converting next to a dataset's images is
    allowed, writing over its files is not.

    Raises
    ------
    OmnibenchError
        For an unknown target format.
    """
    dst = Path(dst)
    targets = _frame_targets(clip, dst, to)
    if to == "native":
        path = _native_path(dst)
        stem = path.name.removesuffix(SUFFIX)
        targets = [OutputTarget(path, "the native annotation")]
        if clip.roi is not None:
            targets.append(OutputTarget(path.parent / f"{stem}.roi.png", "the ROI mask"))
        if sum(len(v) for v in clip.ground_truth.values()) > PARQUET_ROWS:
            targets.append(OutputTarget(path.parent / f"{stem}.objects.parquet", "the object table"))
        if clip.label_mask is not None:
            targets.append(OutputTarget(path.parent / "labels", "the label masks", "folder"))
        return tuple(targets)
    if to == "mot":
        return (OutputTarget(dst / "gt" / "gt.txt", "the MOT annotation"),
                OutputTarget(dst / "seqinfo.ini", "the MOT sequence information"), *targets)
    if to in ("coco", "cvat"):
        return (OutputTarget(dst, f"the {to.upper()} annotation"), *targets)
    if to == "yolo":
        return (OutputTarget(dst / "labels", "the YOLO labels", "folder"),
                OutputTarget(dst / "data.yaml", "the YOLO dataset file"), *targets)
    if to == "voc":
        return (OutputTarget(dst / "Annotations", "the VOC annotations", "folder"), *targets)
    raise OmnibenchError(str(dst), f"unknown target format {to!r} (choose from {', '.join(TARGETS)})")


def convert_clip(clip: Clip, dst: str | Path, to: str) -> Path:
    """Write ``clip``'s annotation as format ``to`` at ``dst``.

    Parameters
    ----------
    clip : Clip
        A clip opened by :func:`omnibench.clips.loader.open_clip` (its frame source must
        be a :mod:`omnibench.clips.sources` source).
    dst : str or Path
        native: the ``.omnibench.json`` file (or a folder, then ``clip.omnibench.json``);
        mot: the sequence folder; coco: the ``.json`` file; cvat: the ``.xml`` file; yolo, voc: the
        dataset folder (labels only; the images stay where they are).
    to : {"native", "mot", "coco", "cvat", "yolo", "voc"}
        Target format.

    Returns
    -------
    Path
        The main file written.

    Raises
    ------
    OmnibenchError
        For an unknown target, a clip without a file-backed frame source, COCO from a
        video (COCO, YOLO and VOC need image files), or CVAT without track ids.
    """
    dst = Path(dst)
    source = clip.open_frames
    if isinstance(source, PackedSource | ArraySource):
        if to == "native":
            return _store_to_native(clip, source, dst)
        source = _write_frames(source, _frame_folder(dst, to))
    if not isinstance(source, VideoSource | ImageListSource):
        raise OmnibenchError(str(dst), "the clip's frames are not a file-backed source; cannot point at them")
    if to == "native":
        return _to_native(clip, source, dst)
    if to == "mot":
        return write_mot(dst, clip.info, clip.ground_truth, frames=Path(source.path).resolve())
    if to in ("coco", "yolo", "voc") and isinstance(source, VideoSource):
        raise OmnibenchError(str(dst), f"{to.upper()} names image files, but the frames are a video "
                             f"({source.path}); convert to native, mot or cvat instead")
    if to == "yolo":
        return write_yolo(dst, clip.info, clip.ground_truth, image_files=source.files)
    if to == "voc":
        return write_voc(dst, clip.info, clip.ground_truth, image_files=source.files)
    if to == "coco":
        names = [relative_path(f.resolve(), dst.parent.resolve()) for f in source.files]
        return write_coco(dst, clip.info, clip.ground_truth, image_files=names)
    if to == "cvat":
        frames, pattern = _frames_reference(source)
        return write_cvat(dst, clip.info, clip.ground_truth, frames=frames, frame_pattern=pattern)
    raise OmnibenchError(str(dst), f"unknown target format {to!r} (choose from {', '.join(TARGETS)})")


def _native_path(dst: Path) -> Path:
    """The native annotation file for ``dst`` (a ``.omnibench.json`` file, or a folder: its ``clip.omnibench.json``)."""
    path = dst if dst.name.endswith(".json") else dst / "clip.omnibench.json"
    if not path.name.endswith(SUFFIX):
        raise OmnibenchError(str(dst), f"a native annotation file must end in {SUFFIX}")
    return path


def _to_native(clip: Clip, source: VideoSource | ImageListSource, dst: Path) -> Path:
    path = _native_path(dst)
    frames, pattern = _frames_reference(source)
    return write_native(path, clip.info, clip.ground_truth, frames=frames, labels=_labels(clip, path), roi=clip.roi,
                        frame_pattern=pattern, frame_conditions=clip.frame_conditions)


def _labels(clip: Clip, path: Path) -> Path | None:
    """Write the clip's label masks as ``labels/%06d.png`` next to ``path`` (None when it has none)."""
    if clip.label_mask is None:
        return None
    labels = path.parent / "labels"
    for i in range(clip.info.num_frames):
        ok, png = cv2.imencode(".png", clip.label_mask(i))
        if not ok:
            raise OmnibenchError(f"{labels} frame {i}", "cannot encode the label mask as PNG")
        storage.write_bytes(labels / f"{i:06d}.png", png.tobytes())
    return labels


def _frame_folder(dst: Path, to: str) -> Path:
    """Where :func:`convert_clip` writes a frame store's frames for target ``to`` (:data:`FRAME_FOLDERS`)."""
    if to in FRAME_FOLDERS:
        return dst / FRAME_FOLDERS[to]
    return dst.parent / f"{dst.stem}_frames"


def _frame_targets(clip: Clip, dst: Path, to: str) -> list[OutputTarget]:
    """The image folder a conversion of a frame store to ``to`` fills (none for native or other sources)."""
    if to == "native" or to not in TARGETS or not isinstance(clip.open_frames, PackedSource | ArraySource):
        return []
    return [OutputTarget(_frame_folder(dst, to), "the frame images", "folder")]


def _write_frames(source: PackedSource | ArraySource, folder: Path) -> ImageFolderSource:
    """Write every frame of a frame store as a lossless PNG (``000001.png`` = frame 0); the folder as a source."""
    for i, frame in enumerate(source):
        ok, png = cv2.imencode(".png", frame)
        if not ok:
            raise OmnibenchError(f"{folder} frame {i + 1}", "cannot encode the frame as PNG")
        storage.write_bytes(folder / f"{i + 1:06d}.png", png.tobytes())
    return ImageFolderSource(folder, fps=source.fps)


def _store_to_native(clip: Clip, source: PackedSource | ArraySource, dst: Path) -> Path:
    """A clip whose frames are an omnibench frame store: a native annotation pointing at the store."""
    path = _native_path(dst)
    return write_native(path, clip.info, clip.ground_truth, frames=source.path.resolve(), labels=_labels(clip, path),
                        roi=clip.roi, frame_conditions=clip.frame_conditions)


def _frames_reference(source: VideoSource | ImageListSource) -> tuple[Path, str | None]:
    """The video file, or the image folder and pattern, that reproduce ``source``'s frame order."""
    if isinstance(source, VideoSource):
        return source.path.resolve(), None
    if isinstance(source, ImageFolderSource):
        return source.path.resolve(), source.pattern
    folders = {f.parent.resolve() for f in source.files}
    if len(folders) == 1:
        folder = folders.pop()
        if [f.resolve() for f in ImageFolderSource(folder).files] == [f.resolve() for f in source.files]:
            return folder, None
    raise OmnibenchError(str(source.path), "the frame images are not exactly the numbered images of one folder; "
                         "the native format cannot list them one by one")
