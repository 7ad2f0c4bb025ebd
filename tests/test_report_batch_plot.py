"""batch.png draws a log sweep on a log axis and says κ_jerk's unit (issue 33 item 7)."""

import numpy as np

from optitraj.report.batch import is_log_sweep, kappa_label, plot_sweep


def test_log_sweep_is_detected():
    assert is_log_sweep(list(np.geomspace(1e-3, 1, 8)))
    assert not is_log_sweep(list(np.linspace(0.1, 1, 8)))
    assert not is_log_sweep([1.0, 2.0])


def test_batch_png_uses_a_log_axis_and_labels_kappa(tmp_path, monkeypatch):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    xs = np.geomspace(1e-3, 1, 6)
    recs = [{"case": "c", "params": {"w": float(x)}, "duration_s": 1 + x,
             "metrics": {"kappa_jerk": 2 - x}, "units": ["rad", "rad"]} for x in xs]
    seen = {}
    real_close = plt.close

    def keep(fig=None):  # look at the axes before the figure is closed
        seen["axes"] = fig.axes if fig is not None else []
        real_close(fig)

    monkeypatch.setattr(plt, "close", keep)
    plot_sweep(recs, "w", tmp_path / "batch.png")
    assert (tmp_path / "batch.png").stat().st_size > 1000
    assert [ax.get_xscale() for ax in seen["axes"]] == ["log", "log"]
    assert seen["axes"][1].get_ylabel() == "κ_jerk [rad/s^2.5]"
    assert kappa_label([{"units": ["rad"]}, {"units": ["m"]}]) == "κ_jerk [(joint unit)/s^2.5]"
