"""A family of turn scenarios built in a loop: the IMM against the CA Kalman
filter as the bank angle grows, as a figure of RMSE against bank angle.

    PYTHONPATH=build/release/python /usr/bin/python3 examples/python/turn_family.py [OUT_DIR]
"""
import pathlib
import sys

import matplotlib

matplotlib.use("Agg")  # off-screen: no display needed
import matplotlib.pyplot as plt

import chaostrack as ct

out = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else ".")
out.mkdir(parents=True, exist_ok=True)
banks = [10, 20, 30, 40, 50, 60]
rmse = {"imm": [], "ca-kalman": []}
for bank in banks:
    scenario = ct.Scenario.from_dict({
        "name": f"turn-{bank}",
        "source": {"type": "uav3dof",
                   "maneuvers": [{"maneuver": "level", "duration": 10},
                                 {"maneuver": "turn", "duration": 30, "bank": bank}]},
        "sensor": {"gaussian": {"sigma": 1.0}},
        "predictors": [{"type": "imm", "measurement_noise": 1.0},
                       {"type": "ca-kalman", "process_noise": 1.0, "measurement_noise": 1.0}],
        "metrics": {"warmup": 20},
    })
    metrics = ct.run(scenario).metrics
    for p in metrics["predictors"]:
        rmse[p["name"]].append(p["rmse_3d"])

for name, values in rmse.items():
    plt.plot(banks, values, marker="o", label=name)
    print(name, " ".join(f"{v:.3f}" for v in values))
plt.xlabel("bank angle (deg)")
plt.ylabel("next-sample 3-D RMSE (m)")
plt.title("Coordinated turns, 1 m sensor noise")
plt.legend()
plt.grid(alpha=0.3)
plt.savefig(out / "turn_family.png", dpi=100)
print("wrote", out / "turn_family.png")
