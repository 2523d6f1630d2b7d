"""Named coupling schemes: `coupling.scheme: NAME` stands for the coupling keys below.

A scheme is a layer of settings under the entry that names it: the entry's own keys
win over its scheme's (sedflow/config/layers.py). docs/validation/README.md ("Case 1
schemes") compares them. Bandwidths b are ours: a Gaussian of variance b^2/2, i.e.
sigma = b/sqrt(2) (SediFoam's input: sigma = 1.41, 1.0, 1.41 dp).
"""
from __future__ import annotations

# the authors' BL24 input (xiaoh/sediFoam): smoothed eps_s, Us and drag with sigma =
# 1.41, 1.0, 1.41 dp, the fluid velocity of the grain's own cell (UfSmooth 0), the
# fluid's drag all explicit, model A with the pressure-gradient force and lift
# (particleLift 1; added mass off, as there). Model A with an implicit fluid drag grows
# an odd-even oscillation in a dense bed; the explicit drag does not
# (docs/validation/README.md).
_SEDIFOAM = {"model": "A", "forces": ["pressure_gradient", "buoyancy", "lift"],
             "fluid_drag": "explicit",
             "averaging": {"weights": "trilinear", "smoothing": "diffusion",
                           "bandwidth": [2.0, 1.4142135623730951, 2.0], "steps": 3,
                           "sample": "cell", "confine": False}}

SCHEMES = {
    # the drag pair confined to the grains vertically (no drag in clear fluid at all),
    # smoothed horizontally as the paper does, the fluid's drag implicit
    "sedflow": {"model": "B", "forces": ["buoyancy", "lift"], "fluid_drag": "implicit",
                "averaging": {"weights": "sphere", "smoothing": "diffusion",
                              "bandwidth": [4.0, 0.0, 4.0], "sample": "adjoint"}},
    # the paper's printed bandwidths, b = 4, 2, 4 dp, applied to every exchanged field
    # (the implicit Ksl smoothed too, so some drag reaches clear fluid)
    "sun_xiao_2016": {"model": "B", "forces": ["buoyancy"], "fluid_drag": "implicit",
                      "averaging": {"weights": "trilinear", "smoothing": "diffusion",
                                    "bandwidth": [4.0, 2.0, 4.0], "sample": "adjoint", "confine": False}},
    "sedifoam": _SEDIFOAM,
    # sedifoam_confined's averaging with the fluid's drag implicit and model B (the drag
    # carries the pressure gradient, so it acts with each grain's current velocity over
    # the interval): a packed bed stays at rest with the fluid stepping every 30 DEM steps,
    # where model A's explicit drag overshoots above ~7 (2a) and its implicit one does not
    # keep a bed at rest (docs/validation/numerics.md)
    "implicit_b": {**_SEDIFOAM, "model": "B", "forces": ["buoyancy", "lift"], "fluid_drag": "implicit",
                   "averaging": {**_SEDIFOAM["averaging"], "confine": True}},
    # sedifoam with its vertical smoothing kept inside the layers the grains touch: the
    # same scheme in the bed, no drag in the clear fluid above it (Case 1's scheme)
    "sedifoam_confined": {**_SEDIFOAM, "averaging": {**_SEDIFOAM["averaging"], "confine": True}},
}
