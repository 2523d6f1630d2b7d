import json
import shlex


def overrides(case):
    """`--set key=value` arguments for a case at the configured scale."""
    sets = config.get("overrides", {}).get(config["scale"], {}).get(case, {})
    return " ".join(f"--set {shlex.quote(f'{k}={json.dumps(v)}')}" for k, v in sets.items())
