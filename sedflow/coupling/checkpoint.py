"""Checkpoints of a coupled run, so that a killed run resumes from the last one.

A checkpoint (output/checkpoint/) is, at one exchange k: LIGGGHTS' restart file
(dem.restart: grains, velocities, contact history), OpenFOAM's fields of that time (its
own time folder, written on request), the coupler's state (the forces of the interval
that follows, the momentum books) and the number of rows of every record. state.npz is
replaced last: it is what makes a checkpoint valid.
"""
from __future__ import annotations

import json
import os
from pathlib import Path

import numpy as np

STATE_KEYS = ("K", "u", "u_adj", "v", "x", "explicit", "to_fluid")


class Checkpoint:
    def __init__(self, folder: Path):
        self.folder = Path(folder)
        self.state_file = self.folder / "state.npz"
        self.dem_file = self.folder / "dem.restart"

    def exists(self) -> bool:
        return self.state_file.exists()

    def save(self, k: int, fluid_time: float, dem, coupler, records: dict) -> None:
        self.folder.mkdir(parents=True, exist_ok=True)
        tmp_restart = self.folder / "dem.restart.tmp"
        dem.command(f"write_restart {tmp_restart}")
        last = coupler.last
        meta = {"k": k, "fluid_time": fluid_time, "dem_step": int(dem.state().step), "records": records,
                "fluid_paired": coupler._fluid_paired.tolist(), "fluid_stepped": coupler._fluid_stepped}
        tmp_state = self.folder / "state.tmp.npz"
        np.savez(tmp_state, eps_s=coupler.eps_s, meta=json.dumps(meta),
                 **{key: getattr(last, key) for key in STATE_KEYS})
        os.replace(tmp_restart, self.dem_file)
        os.replace(tmp_state, self.state_file)

    def load(self) -> dict:
        with np.load(self.state_file) as z:
            state = {key: z[key] for key in z.files if key != "meta"}
            state["meta"] = json.loads(str(z["meta"]))
        return state
