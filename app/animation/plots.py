"""Plots of the evaluation (matplotlib, Agg backend, imported only when plotting)."""

from __future__ import annotations

from app.atomic import atomic_path

STYLE = {"map-mp": ("#c0392b", "o", "-"), "map-global": ("#e67e22", "s", "--"),
         "no-shape-prior": ("#8e44ad", "^", "--"), "no-motion-prior": ("#2980b9", "v", "--"),
         "hpca-mp": ("#27ae60", "D", "-"), "tps": ("#7f8c8d", "x", ":"), "controls-only": ("#34495e", "+", ":")}


def evaluation_plot(report: dict, path: str) -> None:
    """Fig. 7 (error against the number of controls) when the report has a sweep, else a bar chart."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=120)
    if "sweep" in report:
        sweep = report["sweep"]
        for method, errors in sweep["methods"].items():
            colour, marker, line = STYLE.get(method, ("black", ".", "-"))
            ax.plot(sweep["n_controls"], errors, line, color=colour, marker=marker, label=method, ms=4)
        ax.set_xlabel("number of controls")
        ax.set_xticks(sweep["n_controls"])
        # A spline through a few nearly collinear controls extrapolates wildly: a log axis
        # keeps both it and the model-based methods readable.
        ax.set_yscale("log")
        ax.set_title(f"Error against the number of controls ({report['layout']}, {report['protocol']})",
                     fontsize=9)
    else:
        names = list(report["methods"])
        means = [report["methods"][m]["nme_mean"] for m in names]
        medians = [report["methods"][m]["nme_median"] for m in names]
        colours = [STYLE.get(m, ("grey",))[0] for m in names]
        ax.bar(range(len(names)), means, color=colours, alpha=0.85, label="mean")
        ax.plot(range(len(names)), medians, "k_", ms=18, label="median")
        ax.set_xticks(range(len(names)), names, rotation=30, ha="right", fontsize=8)
        ax.set_title(f"{report['n_pairs']} pairs ({report['layout']}), {len(report['controls'])} controls, "
                     f"{report['protocol']}", fontsize=9)
    ax.set_ylabel("NME (mean distance / outer-eye-corner distance)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    with atomic_path(path, suffix=".png") as tmp:
        fig.savefig(tmp, format="png")
    plt.close(fig)
