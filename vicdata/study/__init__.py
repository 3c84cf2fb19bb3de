"""The study (``vicdata study``): run (datasets, students, evaluations), the shipping rule, figures,
report."""
from vicdata.study.config import FAMILIES, FLIGHT_LIKE, HELDOUT, StudyConfig, lowpass_twin, twin_label
from vicdata.study.run import Study, run_study

__all__ = ["FAMILIES", "FLIGHT_LIKE", "HELDOUT", "Study", "StudyConfig", "lowpass_twin", "run_study", "twin_label"]
