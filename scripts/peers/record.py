"""Where the peer scripts put their figures for `cargo xtask bench --peers`.

`record(key, seconds, peer, note)` appends one JSON line {"key", "seconds", "peer", "note"} to
the file named by the environment variable IMPULSO_PEERS_JSONL (scripts/peers/run_all.sh sets
it to target/bench/peers.jsonl); without that variable it does nothing, so each script still
runs on its own and only prints. The keys are the ones xtask/src/bench/peers.rs pairs with
Impulso's benchmarks: keep them in step.
"""

import json
import os


def record(key, seconds, peer="", note=""):
    path = os.environ.get("IMPULSO_PEERS_JSONL")
    if not path:
        return
    with open(path, "a") as f:
        f.write(json.dumps({"key": key, "seconds": seconds, "peer": peer, "note": note}) + "\n")
