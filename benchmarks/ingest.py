"""MCAP ingestion throughput (issue 4): ``ingest`` messages/s vs merely iterating the decoded
messages with the mcap reader, same file, same run. Prints one JSON object as its last line."""
from __future__ import annotations

import json
import os
import shutil
import tempfile
import time
from pathlib import Path

os.environ.setdefault("HF_HUB_OFFLINE", "1")

from mcap.reader import make_reader  # noqa: E402
from mcap_ros2.decoder import DecoderFactory  # noqa: E402

from vicdata.flight.ingest import ingest  # noqa: E402
from vicdata.flight.synth import synth_flights  # noqa: E402


def iterate(path: Path) -> int:
    n = 0
    with open(path, "rb") as f:
        for _ in make_reader(f, decoder_factories=[DecoderFactory()]).iter_decoded_messages():
            n += 1
    return n


def main(rounds: int = 5) -> dict:
    tmp = Path(tempfile.mkdtemp(prefix="vicdata-ingest-"))
    log = synth_flights(tmp / "logs", count=1, seed=0, duration=10.0)[0]["file"]
    best_iter = best_ingest = 0.0
    for r in range(rounds):
        t0 = time.perf_counter()
        n = iterate(Path(log))
        best_iter = max(best_iter, n / (time.perf_counter() - t0))
        t0 = time.perf_counter()
        prov = ingest([log], tmp / f"ds{r}")
        best_ingest = max(best_ingest, prov["logs"][0]["messages"] / (time.perf_counter() - t0))
    shutil.rmtree(tmp, ignore_errors=True)
    return {"messages": n, "iterate_msgs_per_s": round(best_iter), "ingest_msgs_per_s": round(best_ingest),
            "ingest_vs_iterate": round(best_ingest / best_iter, 3), "rounds": rounds}


if __name__ == "__main__":
    r = main()
    print(f"ingest {r['ingest_msgs_per_s']} msgs/s vs iterate {r['iterate_msgs_per_s']} msgs/s "
          f"({r['ingest_vs_iterate']}x), {r['messages']} messages")
    print(json.dumps(r))
