"""Plans the default scene, plots the fuel each spacecraft burns (with matplotlib, if installed)
and renders one still, all through the `pivot` module (pip install ./python)."""

from pathlib import Path

import numpy as np

import pivot

ROOT = Path(__file__).resolve().parents[2]
OUT = ROOT / "out" / "python"


def main():
    scene = pivot.load_scene(ROOT / "scenes" / "default.toml")
    plan = scene.plan()
    print(f"{plan['scene']}: {plan['model']}, mu = {plan['mu']}, {plan['duration_total']:.0f} s")
    for sc in plan["spacecraft"]:  # one rotation: its own; a sequence: the totals
        print(f"  {sc['name']:>6}: {sc['fuel_used']:.6f} kg of {sc['fuel_initial']} kg")

    sim = scene.simulate(closed_loop=True)
    burnt = sim["fuel"][0] - sim["fuel"]  # (T, N): fuel burnt so far, per spacecraft
    OUT.mkdir(parents=True, exist_ok=True)
    try:
        import matplotlib

        matplotlib.use("Agg")
        import matplotlib.pyplot as plt
    except ImportError:
        print("matplotlib is not installed: no plot (pip install matplotlib)")
    else:
        fig, ax = plt.subplots(figsize=(7, 4))
        for i, name in enumerate(sim["names"]):
            ax.plot(sim["t"], burnt[:, i], label=name)
        ax.set(xlabel="t (s)", ylabel="fuel burnt (kg)", title=plan["scene"])
        ax.legend()
        fig.tight_layout()
        fig.savefig(OUT / "fuel.png", dpi=120)
        print(f"plot: {OUT / 'fuel.png'}")

    try:
        img = scene.render(t=plan["duration_total"] / 2, size=(640, 360), backend="gl")
    except RuntimeError as e:
        print(f"no still: {e}")
        return
    print(f"still: {img.shape} {img.dtype}, {len(np.unique(img.reshape(-1, 4), axis=0))} colours")
    print(scene.render_sequence(OUT / "frames", frames=2, size=(640, 360), backend="gl"), end="")


if __name__ == "__main__":
    main()
