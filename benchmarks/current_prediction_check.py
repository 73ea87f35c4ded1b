"""PGOA in a random current with and without the current in its prediction (tuning seeds).

For seeds 1-4 of simple, dense and vortex, in the bench's random current of peak PEAK m/s
(pgoa bench --current), runs PGOA with predict_current true and false and prints outcome,
minimum clearance [m] and path ratio of each. Run: python benchmarks/current_prediction_check.py 0.5
"""
import dataclasses as dc, sys
from pgoa_drake.experiments import bench
from pgoa_drake.experiments.simulation import run_episode
peak=float(sys.argv[1])
for kind in ("simple","dense","vortex"):
    for seed in range(1,5):
        job = bench.make_jobs([kind], ["pgoa"], [seed], bench.scenarios_dir(None))[0]
        base = bench.conditioned_job_scenario(bench.Conditions({}, peak), job)
        out=[]
        for pc in (True, False):
            sc = dc.replace(base, planner=dc.replace(base.planner, predict_current=pc))
            m = run_episode(sc).metrics
            out.append(f"{m['outcome']:8s} {m['min_clearance_m']:5.1f} {m['path_length_ratio'] or float('nan'):.3f}")
        print(kind, seed, " | ".join(out), flush=True)
