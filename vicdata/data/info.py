"""``vicdata info``: a summary of a dataset."""
from __future__ import annotations

from pathlib import Path

from vicdata.data.lerobot_v3 import DEFAULT_FEATURES
from vicdata.data.load import DatasetError, check_complete, read_provenance
from vicdata.data.provenance import recover


def _size(root: Path) -> int:
    return sum(p.stat().st_size for p in root.rglob("*") if p.is_file())


def describe(root: str | Path) -> str:
    root = Path(root)
    info = check_complete(root)
    prov = read_provenance(root)
    if prov is None:                           # rewritten by another tool (e.g. lerobot-edit-dataset)
        return _describe(root, info, recover(root, info))
    try:
        return _describe(root, info, prov)
    except (KeyError, IndexError, TypeError, ValueError, AttributeError) as exc:   # edited by hand, or by another tool
        what = f"no {exc}" if isinstance(exc, KeyError) else str(exc).splitlines()[0] if str(exc) else type(exc).__name__
        raise DatasetError(f"{root / 'meta' / 'vicdata.json'}: not the provenance vicdata writes ({what})") from None


def _describe(root: Path, info: dict, prov: dict | None) -> str:
    lines = [
        f"dataset    {root}",
        f"format     LeRobot {info['codebase_version']}" + (f", {prov.get('format', 'vicdata features')}" if prov else " (not written by vicdata)"),
        f"episodes   {info['total_episodes']}",
        f"frames     {info['total_frames']} ({info['total_frames'] / info['fps']:.1f} s at {info['fps']} fps)",
        f"size       {_size(root) / 1e6:.2f} MB",
    ]
    if prov and prov.get("source") == "flight":
        logs = prov["logs"]
        lines += [f"source     flight logs: {', '.join(l.get('name') or Path(l['file']).name for l in logs)}",
                  f"missing    {', '.join(prov['missing'])} (a flight cannot know them)",
                  "onsets     " + ", ".join(f"{e['contact_onset_s']:.2f} s" for e in prov["episodes"]),
                  f"pipeline   {prov['pipeline']['name']}",
                  "splits     " + ", ".join(f"{k} {len(v)}" for k, v in prov["splits"].items())]
    elif prov and prov.get("recovered"):
        lines.append(f"source     {len(prov['sources']) + len(prov['missing_sources'])} vicdata run(s), recovered "
                     "from the vicdata.source column (meta/vicdata.json was dropped by another tool):")
        for key, src in prov["sources"].items():
            mine = [e for e in prov["episodes"] if e["source_dataset"] == key]
            gen = src.get("generate") or {}
            what = (f"generate {gen.get('surfaces')} teacher {gen.get('teacher')} seed {gen.get('seed')}" if gen
                    else f"{src.get('source', 'vicdata')}")
            lines.append(f"  {key}: {what}: episodes " + ", ".join(
                f"{e['index']}<-{e['source_episode']}" for e in mine[:12]) + (" ..." if len(mine) > 12 else ""))
        for key in prov["missing_sources"]:
            n = sum(e["source_dataset"] == key for e in prov["episodes"])
            lines.append(f"  {key}: {n} episode(s) from a vicdata run whose provenance is not on this machine "
                         f"($VICDATA_HOME/provenance/{key}.json)")
        lines.append("splits     drawn again (the old ones indexed other episodes): "
                     + ", ".join(f"{k} {len(v)}" for k, v in prov["splits"].items()))
    elif prov and "generate" not in prov and "featurized_from" in prov:   # from a dataset vicdata did not write
        lines += [f"pipeline   {prov['pipeline']['name']} (featurized from {prov.get('featurized_from')})"]
    elif prov:
        gen = prov.get("generate", {})
        eps = prov.get("episodes", [])
        surfaces = sorted({e["surface"] for e in eps})
        unstable = sum(bool(e.get("terminated")) for e in eps)
        lines += [f"surfaces   {gen.get('surfaces')}: {', '.join(surfaces)}",
                  f"teacher    {gen.get('teacher')}   seed {gen.get('seed')}   unstable episodes {unstable}",
                  f"pipeline   {prov['pipeline']['name']}: {', '.join(f['name'] for f in prov['pipeline']['features'])}",
                  "splits     " + ", ".join(f"{k} {len(v)}" for k, v in prov["splits"].items())]
    lines.append("features")
    for name, f in info["features"].items():
        if name in DEFAULT_FEATURES:
            continue
        names = f.get("names")
        shown = f" {names}" if names and len(names) <= 6 else ""
        lines.append(f"  {name:30s} {f['dtype']:8s} {str(tuple(f['shape'])):8s}{shown}")
    return "\n".join(lines)
