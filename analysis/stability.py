"""Linear stability of a viscous bedload bed under laminar shear (issue 33, step 4): the
theory the measured growth rates and mode speeds are held against.

A bed h = h_k exp(i k x + s t) under a shear flow of rate gdot at the bed:
- the bed shear stress of the viscous ("double deck") lower layer over a small bump,
  tau_k / tau_0 = 3 Ai(0) (i k gdot / nu)^(1/3) h_k: the stress leads the crest by pi/6
  (P.-Y. Lagree's Basilisk sandbox, comphy-lab/basilisk-C, basilisk-wiki/sandbox/M1EMN/
  Exemples/MLSWbump13.c, after Chouly & Lagree 2012; valid where the layer
  (nu / (gdot k))^(1/3) is thin against the flow depth and thick against the bump);
- the flux follows the laminar bedload law q_sat ~ Phi^n (n = 3.08, Case 1's regression
  1.66 Phi^3.08), relaxed over a saturation length l: l dq/dx + q = q_sat (Kouakou &
  Lagree 2006, as the same sandbox's erosion.h states it);
- Exner: phi_b dh/dt = -dq/dx, phi_b the bed's solid fraction.
Then s = -i k n q_0 T(k) / (phi_b (1 + i k l)), T = 3 Ai(0) (i k gdot / nu)^(1/3): the
growth rate is Re s, the mode's speed -Im s / k. With l = 0 every wave grows (this is the
upper bound: s ~ k^(4/3)); a mode is neutral where k l = tan(pi/6) = 1/sqrt(3), so waves
shorter than 2 pi sqrt(3) l decay. Bed-slope gravity, which also stabilises, is left out:
the laminar law has no threshold to correct. The library holds no citable value of l in
grain diameters (Charru 2006 and Charru & Hinch 2006 are not in it), so the measured
growth and decay are turned into the range of l the theory allows instead: the shortest l
at which every measured mode's rate is within two uncertainties of the theory's (a mode
the theory grows faster than measured needs a longer l), and at that l the theory's
fastest wavelength, 2 pi l / (k l)*, with (k l)* = 0.3098 the maximum of
(k l)^(4/3) (1 - sqrt(3) k l) / (1 + (k l)^2), and its growth rate.

    python -m sedflow.analysis.stability OUT_DIR CASE GROWTH_JSON FORMATION_RESULT_DIR SEEDED_RESULT_DIR ...

writes OUT_DIR/theory.md and theory.json: each measured mode beside the theory at l = 0,
and the l at which the theory's mode is neutral (dp and nu of the catalogue's CASE); and
saturation_length.json (the bound on l and the fastest mode there), also below the table.
"""
from __future__ import annotations

import json
import math
import sys
from pathlib import Path

import numpy as np
from scipy.optimize import brentq, minimize_scalar

__all__ = ["FASTEST_KL", "LAW_EXPONENT", "dispersion", "fastest_wavelength", "least_saturation_length",
           "neutral_length", "saturation_bound", "stress_response", "theory_rows"]

AI0 = 0.3550280538878172      # Ai(0)
LAW_EXPONENT = 3.08           # d ln q / d ln tau of 1.66 Phi^3.08
# Re s at fixed l goes as x^(4/3) (1 - sqrt(3) x) / (1 + x^2) in x = k l: its maximum
FASTEST_KL = float(minimize_scalar(lambda x: -x ** (4 / 3) * (1 - math.sqrt(3) * x) / (1 + x * x),
                                   bounds=(1e-9, 1 / math.sqrt(3)), method="bounded", options={"xatol": 1e-12}).x)


def stress_response(k, gdot: float, nu: float):
    """tau_k / (tau_0 h_k), 1/m, complex: the viscous lower layer's bed stress per bed height."""
    return 3 * AI0 * (1j * np.asarray(k, float) * gdot / nu) ** (1 / 3)


def dispersion(k, q0: float, phi_b: float, gdot: float, nu: float, l_sat: float = 0.0,
               n: float = LAW_EXPONENT):
    """s(k) (1/s, complex) of h ~ exp(i k x + s t): Re s the growth rate, -Im s / k the speed."""
    k = np.asarray(k, float)
    return -1j * k * n * q0 * stress_response(k, gdot, nu) / (phi_b * (1 + 1j * k * l_sat))


def neutral_length(wavelength: float) -> float:
    """The saturation length at which a mode of this wavelength neither grows nor decays."""
    return wavelength / (2 * math.pi * math.sqrt(3))


def fastest_wavelength(l_sat: float) -> float:
    """The wavelength that grows fastest at saturation length l_sat (the same units)."""
    return 2 * math.pi * l_sat / FASTEST_KL


def least_saturation_length(k: float, rate: float, q0: float, phi_b: float, gdot: float, nu: float) -> float:
    """The shortest l at which the theory's growth rate Re s (1/s) of mode k has fallen to
    `rate`: 0 where it is no faster at l = 0, inf where no l brings it that low. Re s falls
    with l up to k l = sqrt(3) (its least value) and then rises back to zero."""
    def excess(l):
        return complex(dispersion(k, q0, phi_b, gdot, nu, l)).real - rate
    if excess(0.0) <= 0:
        return 0.0
    l_far = math.sqrt(3) / k
    if excess(l_far) > 0:
        return math.inf
    return brentq(excess, 0.0, l_far, xtol=1e-15, rtol=1e-12)


def saturation_bound(rows: list[dict], dp: float) -> dict:
    """The shortest saturation length (dp) that leaves every measured mode of theory_rows
    no more than two uncertainties slower than the theory says, which mode sets it, and
    the theory's fastest mode there (rates in ub/H of the bounding mode's run)."""
    need = []
    for r in rows:
        scale = r["h_over_ub"]                                 # (1/s) -> ub/H of its run
        k = 2 * math.pi / (r["wavelength_dp"] * dp)
        l = least_saturation_length(k, (r["rate"] + 2 * r["uncertainty"]) / scale,
                                    r["q0"], r["phi_b"], r["gdot"], r["nu"])
        need.append((l / dp, r, scale))
    l_dp, r, scale = max(need, key=lambda t: t[0])
    out = {"least_saturation_length_dp": l_dp, "set_by": {"run": r["run"], "wavelength_dp": r["wavelength_dp"]}}
    if math.isfinite(l_dp) and l_dp > 0:
        lam = fastest_wavelength(l_dp * dp)
        rate = complex(dispersion(2 * math.pi / lam, r["q0"], r["phi_b"], r["gdot"], r["nu"], l_dp * dp)).real
        out.update({"fastest_wavelength_dp": lam / dp, "fastest_rate": rate * scale,
                    # from the flat bed's noise (0.1 dp) to Table 3's 2a dune (2 dp)
                    "time_0.1_to_2dp_H_over_ub": math.log(20) / (rate * scale)})
    return out


def _flow(metrics: dict) -> dict:
    """The bed's flux, Shields number, solid fraction and time and velocity scales, from a
    run's metrics.json."""
    q, g = metrics["transport_rate_q_star"], metrics["amplitude_growth_rate"]
    h_over_ub = g["value"] / g["per_second"]           # H / ub, s
    return {"ga": q["Ga"], "phi": q["phi"], "q_star": q["value"], "phi_b": metrics["exner_ratio"]["solid_fraction"],
            "h_over_ub": h_over_ub, "ub": g["H"] / h_over_ub}


def theory_rows(sources: list[tuple[str, dict, list[dict]]], dp: float, nu: float) -> list[dict]:
    """Rows of (source name, its metrics, its measured modes [{wavelength_dp, rate,
    uncertainty, speed?, speed_uncertainty?}]) beside the theory at l = 0."""
    rows = []
    for name, metrics, modes in sources:
        f = _flow(metrics)
        ug = f["ga"] * nu / dp
        # the bed shear rate from its stress (u_tau^2 = nu gdot = Phi ug^2), the flux from q*
        gdot, q0 = f["phi"] * ug * ug / nu, f["q_star"] * ug * dp
        for m in modes:
            lam = m["wavelength_dp"] * dp
            k = 2 * math.pi / lam
            s = complex(dispersion(k, q0, f["phi_b"], gdot, nu))
            rows.append({"source": name, **m, "theory_rate": s.real * f["h_over_ub"],
                         "theory_speed": -s.imag / k / f["ub"],
                         "neutral_l_dp": neutral_length(lam) / dp,
                         "layer_over_dp": (nu / (gdot * k)) ** (1 / 3) / dp,
                         "phi": f["phi"], "q_star": f["q_star"], "phi_b": f["phi_b"], "gdot": gdot,
                         "q0": q0, "nu": nu, "h_over_ub": f["h_over_ub"]})
    return rows


def _modes_of_seeded(growth_rows: list[dict]) -> list[dict]:
    return [{"run": r["run"], "wavelength_dp": r["wavelength_dp"], "rate": r["rate"],
             "uncertainty": r["uncertainty"], "speed": r["speed_over_ub"],
             "speed_uncertainty": r["speed_uncertainty"], "verdict": r["verdict"]} for r in growth_rows]


def main(out: str, case: str, growth_json: str, formation_dir: str, *seeded_dirs: str) -> None:
    from sedflow.analysis.growth import publish, verdict
    from sedflow.config import load_case
    cfg = load_case(Path(__file__).resolve().parent.parent / "config" / "cases.yaml", case)
    dp, nu = cfg.particles.diameter, cfg.fluid.nu
    growth = json.loads(Path(growth_json).read_text())
    form = json.loads((Path(formation_dir) / "metrics.json").read_text())
    sources = []
    by_run = {d.name: d for d in map(Path, seeded_dirs)}
    for r in _modes_of_seeded(growth):
        sources.append((r["run"], json.loads((by_run[r["run"]] / "metrics.json").read_text()), [r]))
    fm = form["fastest_mode_growth_rate"]["modes"][:4]
    # the flat bed's modes start in its own noise, whose amplitude halves or doubles by
    # chance: their verdict is the fit's alone (the twofold rule is for seeded modes)
    sources.append((Path(formation_dir).name, form, [
        {"run": Path(formation_dir).name, "wavelength_dp": m["wavelength"], "rate": m["rate"],
         "uncertainty": m["uncertainty"], "verdict": verdict(m["rate"], m["uncertainty"]),
         **({"speed": m["speed"], "speed_uncertainty": m["speed_uncertainty"]} if "speed" in m else {})}
        for m in fm]))
    head = ["| run | wavelength / dp | measured growth rate (ub/H) | | theory at l = 0 (ub/H) | neutral at l (dp) | "
            "measured speed / ub | theory speed at l = 0 / ub | lower layer / dp |",
            "|---|---|---|---|---|---|---|---|---|"]

    def line(r):
        speed = f"{r['speed']:.4f} ± {r['speed_uncertainty']:.4f}" if "speed" in r else "–"
        return (f"| {r['run']} | {r['wavelength_dp']:.0f} | {r['rate']:+.4f} ± {r['uncertainty']:.4f} | "
                f"{r['verdict']} | {r['theory_rate']:+.4f} | {r['neutral_l_dp']:.1f} | {speed} | "
                f"{r['theory_speed']:.4f} | {r['layer_over_dp']:.1f} |")
    rows = theory_rows(sources, dp, nu)
    publish(out, rows, "theory.json", "theory.md", head, line)
    b = saturation_bound(rows, dp)
    (Path(out) / "saturation_length.json").write_text(json.dumps(b, indent=2) + "\n")
    text = (f"\nEvery measured rate within two uncertainties of the theory's needs l >= "
            f"{b['least_saturation_length_dp']:.1f} dp (set by {b['set_by']['run']}'s "
            f"{b['set_by']['wavelength_dp']:.0f} dp mode)")
    if "fastest_wavelength_dp" in b:
        text += (f"; there the theory's fastest wavelength is {b['fastest_wavelength_dp']:.0f} dp, growing at "
                 f"{b['fastest_rate']:+.4f} ub/H (0.1 -> 2 dp in {b['time_0.1_to_2dp_H_over_ub']:.0f} H/ub)")
    with open(Path(out) / "theory.md", "a") as f:
        f.write(text + ".\n")
    print(text)


if __name__ == "__main__":
    main(*sys.argv[1:])
