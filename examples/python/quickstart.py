#!/usr/bin/env python3
"""railstab from Python: one linear simulation, its summary and its time history.

Notebook-style: each `# %%` cell can be run on its own in Jupyter or VS Code.
Needs a running server and the client on the path (docs/python-client.md):

    railstab-server --listen 127.0.0.1:50051 --data /tmp/railstab &
    PYTHONPATH=build/python /usr/bin/python3 examples/python/quickstart.py \\
        [--server 127.0.0.1:50051] [--plot quickstart.png]
"""
# %% Connect and run the paper's linear case: Table 1 PID gains, 30 ms delay.
import argparse
import sys
from pathlib import Path

import railstab

parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
parser.add_argument("--server", default=railstab.DEFAULT_ADDRESS, help="host:port of railstab-server")
parser.add_argument("--plot", type=Path, help="write a figure of y_f and psi_f (needs matplotlib)")
args, _ = parser.parse_known_args()  # a notebook kernel adds its own arguments

SPEC = Path(__file__).resolve().parent.parent / "paper_table1_tau30.json"

client = railstab.Client(args.server)
job = client.run(SPEC, progress=True)  # progress to stderr; returns once the job has ended
print(f"job {job.id}: {job.state}")
if not job.succeeded:
    sys.exit(f"the job did not succeed: {job.message}")

# %% The summary: a dict with the names of summary.json (result.proto).
s = job.summary
print(f"y_s   = {s['y_s'] * 1e3:.3f} mm     (mean + 3 std of the frame's lateral motion)")
print(f"phi_s = {s['phi_s'] * 1e3:.3f} mrad   (the same for its yaw)")
print(f"stable: {s['stable']}, spectral radius {s['stability']['spectral_radius']:.6f}")
print(f"actuator force: rms {s['actuator_force_rms']:.1f} N, peak {s['actuator_force_peak']:.1f} N")

# %% The time history: timeseries.csv as a pandas DataFrame, one row per sample.
df = client.timeseries(job.id)
print(f"{len(df)} samples, columns {', '.join(df.columns)}")
print(df[["y_f", "psi_f", "F_front", "F_rear"]].describe().loc[["mean", "std", "min", "max"]])

# %% A figure of the frame's motion (optional).
if args.plot:
    try:
        import matplotlib
        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        sys.exit("--plot needs matplotlib (Debian: apt-get install python3-matplotlib)")
    fig, (ax_y, ax_psi) = plt.subplots(2, 1, sharex=True, figsize=(8, 5))
    ax_y.plot(df["t"], df["y_f"] * 1e3)
    ax_y.set_ylabel("y_f [mm]")
    ax_psi.plot(df["t"], df["psi_f"] * 1e3)
    ax_psi.set_ylabel("psi_f [mrad]")
    ax_psi.set_xlabel("t [s]")
    fig.suptitle(job.name)
    fig.savefig(args.plot, dpi=120, bbox_inches="tight")
    print(f"figure: {args.plot}")
client.close()
