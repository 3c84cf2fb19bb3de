import numpy as np
import pytest

from vicdata.surfaces import SurfaceError, load_surfaces, parse_surfaces, suite_names
from vicdata.surfaces.spec import surfaces_to_yaml

TWO_DOCS = """
name: my-wall
patches:
  - {length: 0.6, friction: 0.12}
  - {length: 0.8, friction: 0.58, offset: 0.0}
  - {length: 0.6, friction: 0.12, offset: 0.02, tilt_deg: 3.0}
---
name: my-rock
procedural: {kind: rock, seed: 7, frictions: [0.1, 0.45, 0.9], friction_switch_s: 4.0,
             offset_std: 0.01, tilt_deg_std: 5.0}
"""


def test_design_example_parses_with_both_documents():
    wall, rock = parse_surfaces(TWO_DOCS)
    assert wall.name == "my-wall" and len(wall.patches) == 3
    assert wall.length == pytest.approx(2.0)
    assert wall.patches[2].offset == 0.02 and wall.patches[2].tilt_deg == 3.0
    assert rock.length >= 3.0 and {p.friction for p in rock.patches} <= {0.1, 0.45, 0.9}


def test_profile_is_offset_plus_tilt():
    wall = parse_surfaces(TWO_DOCS)[0]
    # third patch spans s in [1.4, 2.0], centre 1.7, offset 2 cm, 3 degree tilt
    s = np.array([1.5, 1.7, 1.9])
    expected = 0.02 + np.tan(np.deg2rad(3.0)) * (s - 1.7)
    np.testing.assert_allclose(wall.profile(s), expected, atol=1e-12)
    assert wall.profile(np.array([0.3]))[0] == 0.0


def test_procedural_rock_is_deterministic_and_seed_dependent():
    doc = "name: r\nprocedural: {{kind: rock, seed: {}, frictions: [0.1, 0.9]}}\n"
    a1 = parse_surfaces(doc.format(3))[0].patches
    a2 = parse_surfaces(doc.format(3))[0].patches
    b = parse_surfaces(doc.format(4))[0].patches
    assert a1 == a2 and a1 != b


def test_rock_profile_is_continuous_and_switches_friction_every_4s_of_travel():
    rock = parse_surfaces(TWO_DOCS)[1]
    a = rock.arrays()
    # consecutive faces meet at their shared edge (no hidden steps in rock terrain)
    left = a["offset"][1:] - np.tan(a["tilt"][1:]) * (a["end"][1:] - a["start"][1:]) / 2
    right = a["offset"][:-1] + np.tan(a["tilt"][:-1]) * (a["end"][:-1] - a["start"][:-1]) / 2
    np.testing.assert_allclose(left, right, atol=1e-9)
    changes = a["start"][1:][np.diff(a["friction"]) != 0]
    assert len(changes) >= 2
    # the k-th re-draw happens at the first patch edge after k x 0.8 m (4 s at 0.2 m/s)
    marks = 0.8 * np.arange(1, len(changes) + 1)
    assert np.all(changes >= marks - 1e-9) and np.all(changes <= marks + 0.2)


def test_suites_exist_and_heldout_values_are_disjoint_from_training():
    assert set(suite_names()) >= {"train-flat", "train-step", "train-rock", "eval-3patch",
                                  "heldout-flat", "heldout-step", "heldout-rock"}
    def frictions(name):
        return {p.friction for s in load_surfaces(name) for p in s.patches}
    def steps(name):
        return {round(abs(b.offset - a.offset), 4) for s in load_surfaces(name)
                for a, b in zip(s.patches, s.patches[1:]) if abs(b.offset - a.offset) > 1e-9}
    train = frictions("train-flat") | frictions("train-step") | frictions("train-rock")
    for held in ("heldout-flat", "heldout-step", "heldout-rock"):
        assert not frictions(held) & train, held
    assert steps("train-step") == {0.01, 0.02}
    assert not steps("heldout-step") & steps("train-step")
    seeds = lambda name: {s.spec["procedural"]["seed"] for s in load_surfaces(name)}  # noqa: E731
    assert not seeds("heldout-rock") & seeds("train-rock")
    assert not seeds("heldout-flat") & seeds("train-flat")
    # validation walls: training values, fresh terrain, nothing held out
    for fam in ("flat", "step", "rock"):
        val = f"val-{fam}"
        assert len(load_surfaces(val)) == 8 and seeds(val) == set(range(300, 308))
        assert frictions(val) <= train and not frictions(val) & frictions(f"heldout-{fam}")
        if fam != "step":                                   # train-step is written out, not drawn
            assert not seeds(val) & (seeds(f"train-{fam}") | seeds(f"heldout-{fam}"))
    assert steps("val-step") <= steps("train-step")
    mu = [p.friction for p in load_surfaces("eval-3patch")[0].patches]
    assert mu[0] < mu[1] > mu[2] and mu[0] == mu[2]


def test_spec_file_and_round_trip(tmp_path):
    path = tmp_path / "walls.yaml"
    path.write_text(TWO_DOCS)
    surfaces = load_surfaces(path)
    again = parse_surfaces(surfaces_to_yaml(surfaces))
    assert [s.patches for s in again] == [s.patches for s in surfaces]


@pytest.mark.parametrize("text, fragment", [
    ("name: w\npatches:\n- {length: 1.0, friction: -0.2}\n", "patches[0].friction: must be >= 0, got -0.2"),
    ("name: w\npatches:\n- {length: 0.0, friction: 0.2}\n", "patches[0].length: must be > 0, got 0.0"),
    ("name: w\npatches:\n- {length: 1.0, friction: 0.2, colour: red}\n", "unknown key 'colour'"),
    ("name: w\npatches:\n- {length: 1.0, friction: 0.2}\n---\nname: v\nlength: 3\npatches: []\n",
     "document 1: unknown key 'length'"),
    ("name: w\nprocedural: {kind: lava, seed: 1, frictions: [0.1]}\n", "kind: unknown kind 'lava'"),
    ("name: w\nprocedural: {kind: rock, seed: 1, frictions: [0.1], bumpiness: 3}\n", "unknown key 'bumpiness'"),
])
def test_invalid_specs_name_document_key_and_value(text, fragment):
    with pytest.raises(SurfaceError) as err:
        parse_surfaces(text, "walls.yaml")
    message = str(err.value)
    assert "walls.yaml document" in message and fragment in message
    assert "\n" not in message


def test_wall_shorter_than_travel_is_rejected():
    wall = parse_surfaces("name: short\npatches:\n- {length: 1.0, friction: 0.2}\n", "s.yaml")[0]
    with pytest.raises(SurfaceError, match=r"short: patches: the wall is 1.000 m long, shorter than the episode's travel of 2.250 m"):
        wall.check_travel(2.25)


def test_unknown_suite_lists_the_suites():
    with pytest.raises(SurfaceError, match="neither a suite .*train-flat"):
        load_surfaces("no-such-suite")


@pytest.mark.parametrize("name", ["heldout-flat", "heldout-step", "heldout-rock"])
def test_eval_folder_holds_the_heldout_suites_expanded(name):
    from pathlib import Path

    path = Path(__file__).resolve().parents[1] / "eval" / f"{name}.yaml"
    expanded = load_surfaces(path)
    suite = load_surfaces(name)
    assert [s.name for s in expanded] == [s.name for s in suite]
    for a, b in zip(expanded, suite):
        assert len(a.patches) == len(b.patches)
        for p, q in zip(a.patches, b.patches):
            assert p.length == pytest.approx(q.length) and p.friction == q.friction
            assert p.offset == pytest.approx(q.offset, abs=1e-12) and p.tilt_deg == pytest.approx(q.tilt_deg)
