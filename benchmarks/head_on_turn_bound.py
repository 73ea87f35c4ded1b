"""The best a turn away can do against a vessel met head-on, at each AUV speed.

An AUV at the origin heading +x turns to starboard at its full rate u / R_turn (R_turn = 25 m
at any speed) from the moment it first sees the bow of a vessel `--bow` m ahead, and holds
each final heading; the vessel (a box `--length` x `--beam` m on the AUV's line) comes
straight at it at `--vessel-speed`. Printed: the closest approach to the hull [m] for each
AUV speed and final heading. Why PGOA keeps the cruise speed while giving way head-on
(``head_on_at_cruise``): the radius does not shrink when it slows, only the turn does.
Run: python benchmarks/head_on_turn_bound.py
"""

from __future__ import annotations

import argparse
import math


def closest_approach(u: float, turn_to_deg: float, bow: float, length: float, beam: float,
                     vessel_speed: float, radius: float, dt: float = 0.05, duration: float = 60.0) -> float:
    x = y = psi = t = 0.0
    best = math.inf
    while t < duration:
        stern = bow - vessel_speed * t + length
        dx = max(bow - vessel_speed * t - x, 0.0, x - stern)
        best = min(best, math.hypot(dx, max(abs(y) - 0.5 * beam, 0.0)))
        if psi > -math.radians(turn_to_deg):
            psi -= u / radius * dt
        x, y, t = x + u * math.cos(psi) * dt, y + u * math.sin(psi) * dt, t + dt
    return best


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--bow", type=float, default=76.0)
    ap.add_argument("--length", type=float, default=30.0)
    ap.add_argument("--beam", type=float, default=8.0)
    ap.add_argument("--vessel-speed", type=float, default=2.0)
    ap.add_argument("--radius", type=float, default=25.0)
    args = ap.parse_args()
    headings = (30, 45, 60, 90, 120)
    print("AUV speed m/s | " + " | ".join(f"turn to -{h} deg" for h in headings))
    for u in (1.0, 1.5, 2.0, 2.5, 3.0, 3.5):
        cpa = [closest_approach(u, h, args.bow, args.length, args.beam, args.vessel_speed, args.radius)
               for h in headings]
        print(f"{u:13.1f} | " + " | ".join(f"{c:15.1f}" for c in cpa))


if __name__ == "__main__":
    main()
