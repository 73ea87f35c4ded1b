"""Each vehicle model's heading loop under the guidance's heading controller, at several
gains: overshoot, settling time and any sustained swing of heading steps of 10, 30 and
90 deg, at the cruise and at the avoidance speed (``pgoa_drake.vehicle.heading_loop``).
The figures behind each model's ``heading_gain`` (pgoa_drake/config.py).

    python benchmarks/heading_gain_steps.py
    python benchmarks/heading_gain_steps.py --models nomoto --gains 1,0.5,0.3
"""

from __future__ import annotations

import argparse
import dataclasses as dc
import sys

from pgoa_drake.config import AuvConfig, KinematicModel, NomotoModel, RemusModel
from pgoa_drake.vehicle.heading_loop import step_response

MODELS = {"kinematic": KinematicModel, "nomoto": NomotoModel, "remus": RemusModel}
STEPS_DEG = (10.0, 30.0, 90.0)


def main(argv: list[str] | None = None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--models", default="kinematic,nomoto,remus")
    ap.add_argument("--gains", default="1,0.7,0.5,0.4,0.3")
    args = ap.parse_args(argv)
    try:
        models = [MODELS[m.strip()] for m in args.models.split(",")]
        gains = [float(g) for g in args.gains.split(",")]
    except (KeyError, ValueError) as e:
        print(f"error: --models / --gains: {e}", file=sys.stderr)
        return 2
    if not all(g > 0 for g in gains):
        print("error: --gains: every gain must be > 0", file=sys.stderr)
        return 2
    print(f"{'model':14s} {'gain':>5s} {'speed':>5s}  " + "  ".join(
        f"{f'{s:g} deg: over / settle / swing':>30s}" for s in STEPS_DEG) + "  default")
    for cls in models:
        auv = dc.replace(AuvConfig(), model=cls())
        for gain in gains:
            for speed in (auv.cruise_speed, auv.avoidance_speed):
                cells = []
                for step in STEPS_DEG:
                    r = step_response(auv, gain, speed, step)
                    cells.append(f"{max(r.overshoot_deg, 0.0):8.1f} deg {r.settle_s:6.1f} s {r.swing_deg:6.1f} deg")
                mark = "  <-" if gain == auv.model.heading_gain else ""
                print(f"{cls.__name__:14s} {gain:5.2f} {speed:5.1f}  " + "  ".join(f"{c:>30s}" for c in cells) + mark)
    return 0


if __name__ == "__main__":
    sys.exit(main())
