"""Linear spring-dashpot contact: damping and contact time from stiffness and restitution.

LIGGGHTS' hooke/stiffness model uses Fn = kn*delta - m_eff*gamman*vn (gamman in 1/s), so
the damped oscillator delta'' + gamman*delta' + (kn/m_eff)*delta = 0 gives
restitution e = exp(-zeta*pi/sqrt(1-zeta^2)) with gamman = 2*zeta*sqrt(kn/m_eff).
m_eff is m/2 between equal particles and m against a wall or a frozen particle, so the
two need different gamman for the same e (REFERENCE.md §6: 11190 and 7913 1/s).
Tangential: kt = 2/7 kn, gammat = gamman/2 (LAMMPS/LIGGGHTS defaults for NULL).
"""
from __future__ import annotations

import math
from dataclasses import dataclass


@dataclass(frozen=True)
class ContactModel:
    stiffness: float      # kn, N/m
    restitution: float
    friction: float
    diameter: float
    density: float

    @property
    def mass(self) -> float:
        return self.density * math.pi / 6 * self.diameter ** 3

    @property
    def zeta(self) -> float:
        if self.restitution >= 1:
            return 0.0
        ln_e = math.log(self.restitution)
        return -ln_e / math.sqrt(math.pi ** 2 + ln_e ** 2)

    def gamman(self, m_eff: float) -> float:
        return 2 * self.zeta * math.sqrt(self.stiffness / m_eff)

    @property
    def gamman_pp(self) -> float:
        return self.gamman(self.mass / 2)

    @property
    def gamman_pw(self) -> float:
        return self.gamman(self.mass)

    @property
    def contact_time(self) -> float:
        """Particle-particle contact duration (the shorter one, m_eff = m/2)."""
        omega0 = math.sqrt(self.stiffness / (self.mass / 2))
        return math.pi / (omega0 * math.sqrt(1 - self.zeta ** 2))

    def summary(self) -> dict:
        return {"contact_time": self.contact_time, "gamman_pp": self.gamman_pp,
                "gamman_pw": self.gamman_pw, "kt": 2 / 7 * self.stiffness,
                "suggested_dem_timestep": self.contact_time / 50}
