"""The one shape of every metrics.json in sedflow:
{"<metric>": {"value", "reference", "tolerance", "unit", "pass"}, ...}; the tolerance is
relative unless the metric's name ends in "_abs"."""
from __future__ import annotations


def metric(value: float, reference: float, tolerance: float, unit: str,
           absolute: bool = False, **extra) -> dict:
    err = abs(value - reference) if absolute else abs(value - reference) / abs(reference)
    return {"value": value, "reference": reference, "tolerance": tolerance, "unit": unit,
            "pass": bool(err <= tolerance), **extra}
