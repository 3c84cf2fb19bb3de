"""The top-level API a user types first, and names that say what a feature is."""
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]


def test_vicdata_student_is_the_student_class_and_loads_the_shipped_model():
    """Breaks if ``vicdata.Student`` disappears or stops being ``learn.student.Student``, or if
    ``import vicdata`` starts importing torch (it must stay light)."""
    import vicdata
    from vicdata.policies.student import Student

    assert vicdata.Student is Student
    student = vicdata.Student.from_pretrained(ROOT / "models" / "bc-force-all")
    assert student.pipeline.spec["name"] == "paper6-force"
    code = "import sys, vicdata; print('torch' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=ROOT, check=True)
    assert out.stdout.strip() == "False"


def test_unfiltered_feature_sets_do_not_call_their_features_low_passed():
    """Breaks if a feature named ``*_lp`` has no low-pass (a set that drops the cutoff keeps the name)."""
    from vicdata.features.catalogue import feature_set, set_names

    NAMED = {name: feature_set(name) for name in set_names()}
    for name, spec in NAMED.items():
        for f in spec["features"]:
            if f["name"].endswith("_lp"):
                assert f.get("cutoff_hz", 0) > 0, (name, f)
    assert [f["name"] for f in NAMED["paper6-nolowpass"]["features"]][:1] == ["pitch_rate"]
    assert "force_normal" in [f["name"] for f in NAMED["paper6-force"]["features"]]
