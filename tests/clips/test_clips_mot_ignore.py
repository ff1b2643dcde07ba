"""MOTChallenge ignore rules on reading, and what the MOT writer writes (``docs/formats.md``)."""

from __future__ import annotations

import configparser

import pytest

from omnibench.clips.convert import convert_clip
from omnibench.clips.formats.mot import read_mot
from omnibench.clips.formats.native import read_native
from omnibench.clips.summary import describe, summarize
from omnibench.errors import OmnibenchError
from tests.clips.clips_factory import native_clip, outside_allowed, write_images

SIZE = (96, 64)


def mot_folder(root, rows: list[str], name: str = "MOT17-02", frames: int = 3):
    write_images(root / "img1", frames, SIZE, pattern="%06d.jpg", first=1)
    (root / "gt").mkdir(parents=True, exist_ok=True)
    (root / "gt" / "gt.txt").write_text("\n".join(rows) + "\n")
    (root / "seqinfo.ini").write_text(f"[Sequence]\nname={name}\nimDir=img1\nframeRate=25\nseqLength={frames}\n"
                                      f"imWidth={SIZE[0]}\nimHeight={SIZE[1]}\nimExt=.jpg\n")
    return root


def test_flag0_rows_and_mot17_classes_become_ignored_objects_with_trackeval_rules(tmp_path):
    rows = ["1,1,10,10,8,20,1,1,1", "1,2,30,10,8,20,0,1,1", "1,3,50,10,20,10,0,3,1", "1,-1,70,10,8,20,0,7,1",
            "1,4,70,30,8,20,1,8,1", "1,-1,0,40,90,10,0,12,1", "1,5,0,50,90,10,0,9,1", "1,6,20,30,8,8,1,6,1",
            "2,1,11,10,8,20,1,1,0.5"]
    clip = read_mot(mot_folder(tmp_path, rows))
    got = {(o.track_id, o.cls, o.ignore, o.ignore_rule if o.ignore else None) for o in clip.objects(0)}
    assert got == {(1, "pedestrian", False, None), (2, "pedestrian", True, "none"), (3, "vehicle", True, "none"),
                   (None, "pedestrian", True, "match"), (4, "other", True, "match"), (None, "other", True, "match"),
                   (5, "other", True, "none"), (6, "vehicle", False, None)}
    assert clip.info.has_track_ids  # ignored rows may have id -1 beside rows with ids
    assert clip.objects(1)[0].visibility == 0.5
    s = summarize(clip)
    assert s.tracks["pedestrian"] == 1 and s.ignored["pedestrian"] == 2
    assert any("pedestrian: 4 boxes in 1 track (2 ignored)" in line for line in describe(clip, s))


def test_mot20_also_treats_non_motorized_vehicles_as_distractors(tmp_path):
    clip = read_mot(mot_folder(tmp_path, ["1,1,10,10,8,20,1,1,1", "1,6,20,30,8,8,1,6,1"], name="MOT20-01"))
    vehicle = next(o for o in clip.objects(0) if o.track_id == 6)
    assert (vehicle.ignore, vehicle.ignore_rule) == (True, "match")


def test_scored_rows_without_id_beside_rows_with_ids_are_refused(tmp_path):
    with pytest.raises(OmnibenchError, match="some scored rows have id -1"):
        read_mot(mot_folder(tmp_path, ["1,1,10,10,8,20,1,1,1", "1,-1,30,10,8,20,1,1,1"]))


def test_writer_names_an_existing_image_folder_as_imdir_and_omits_it_for_a_video(tmp_path):
    images = read_native(native_clip(tmp_path / "a", frames="frames", projection="perspective"))
    convert_clip(images, tmp_path / "a_mot", "mot")
    ini = configparser.ConfigParser()
    ini.read(tmp_path / "a_mot" / "seqinfo.ini")
    assert (tmp_path / "a_mot" / ini["Sequence"]["imDir"]).resolve() == (tmp_path / "a" / "frames").resolve()
    assert ini["Sequence"]["imExt"] == ".png"
    video = read_native(native_clip(tmp_path / "b", projection="perspective"))
    convert_clip(video, tmp_path / "b_mot", "mot")
    ini = configparser.ConfigParser()
    ini.read(tmp_path / "b_mot" / "seqinfo.ini")
    assert "imDir" not in ini["Sequence"] and "imExt" not in ini["Sequence"]


def test_ignore_rules_survive_mot_to_native_to_mot(tmp_path):
    rows = ["1,1,10,10,8,20,1,1,1", "1,2,30,10,8,20,0,3,1", "1,-1,70,10,8,20,0,7,1", "2,1,12,10,8,20,1,1,1"]
    src = read_mot(mot_folder(tmp_path / "src", rows))
    native = read_native(convert_clip(src, tmp_path / "n.omnibench.json", "native"))
    convert_clip(native, tmp_path / "mot_again", "mot")
    mot = read_mot(tmp_path / "mot_again", outside_allowed())  # its frames are those of src/

    def rules(clip):
        return sorted((f, o.track_id or -1, o.cls, o.ignore, o.ignore_rule) for f, objs in clip.ground_truth.items()
                      for o in objs)

    assert rules(native) == rules(src) == rules(mot)
    assert {r[4] for r in rules(src) if r[3]} == {"none", "match"}
