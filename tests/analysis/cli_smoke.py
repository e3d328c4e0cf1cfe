#!/usr/bin/python3
"""End-to-end check of the analysis commands as a user runs them.

    cli_smoke.py BIN_DIR

BIN_DIR holds gavel-analysis and gavel-synthetic-run. Writes two synthetic runs, checks that
`gavel-analysis analyze --format json` gives valid JSON with the keys scripts read, that md and
csv work, and, when h5py and matplotlib import, that `gavel-analysis plot` writes the figures.
Exit 0 on success, 1 on a failure, 77 when h5py/matplotlib are missing (plot part skipped).
"""

import json
import os
import subprocess
import sys
import tempfile

REQUIRED = ["events", "kappa", "kappa_error", "epsilon", "epsilon_error", "gamma", "gamma_error",
            "ks_statistic", "p_value"]
FIGURES = ["fig01_stress_strain", "fig03_avalanche_closeup", "fig04_energy_stress",
           "fig05_stage_distributions", "fig06_distributions", "fig07_conditional_averages",
           "fig08_exponents", "fig09_interevent", "fig10_correlations", "figS1_durations",
           "figS6_first_quartile", "figS7_energy_squared", "figS_exponent_maps"]


def run(*command, expect=0):
    result = subprocess.run(command, capture_output=True, text=True)
    if result.returncode != expect:
        print("command %s exited %d (expected %d)\nstdout:\n%s\nstderr:\n%s"
              % (" ".join(command), result.returncode, expect, result.stdout, result.stderr))
        sys.exit(1)
    return result


def main():
    bin_dir = sys.argv[1]
    analysis = os.path.join(bin_dir, "gavel-analysis")
    synthetic = os.path.join(bin_dir, "gavel-synthetic-run")
    with tempfile.TemporaryDirectory() as folder:
        runs = []
        for sample in ("D5kSc5", "L5kSc5"):
            path = os.path.join(folder, sample + ".h5")
            run(synthetic, path, "--sample", sample, "--seed", "3")
            runs.append(path)
        report = os.path.join(folder, "report.json")
        run(analysis, "analyze", *runs, "--format", "json", "--out", report, "--store", "none")
        with open(report) as f:
            data = json.load(f)
        assert len(data["runs"]) == 2, "two runs expected"
        for entry in data["runs"]:
            for key in REQUIRED:
                assert key in entry, "key %s missing" % key
                assert entry[key] is not None, "key %s is null for %s" % (key, entry["name"])
            assert 1.2 < entry["kappa"] < 2.1 and 1.1 < entry["epsilon"] < 1.7, entry["name"]
        assert data["pooled"]["runs"] == 2
        # Two samples of different N and sigma_x: two groups of one run each, never pooled together.
        groups = data["pooled"]["groups"]
        assert [g["runs"] for g in groups] == [["D5kSc5"], ["L5kSc5"]], groups
        assert not any(g["fitted"] for g in groups) and all(g["kappa"] is None for g in groups)
        print("analyze json: ok (kappa %s)" % ", ".join("%.3f" % r["kappa"] for r in data["runs"]))
        markdown = run(analysis, "analyze", *runs, "--store", "none").stdout
        assert "## Exponents (Table II)" in markdown and "| D5kSc5 |" in markdown
        csv = run(analysis, "analyze", *runs, "--format", "csv", "--store", "none").stdout.splitlines()
        assert len(csv) == 3 and csv[0].startswith("file,name,preset")
        # The stored /analysis group, read with h5py when available.
        run(analysis, "analyze", runs[0], "--store", "file", "--out", os.devnull)
        try:
            import h5py  # noqa: F401
            import matplotlib  # noqa: F401
        except ImportError as error:
            print("plot part skipped (%s)" % error)
            return 77
        with h5py.File(runs[0], "r") as f:
            group = f["analysis"]
            assert abs(group.attrs["kappa"] - data["runs"][0]["kappa"]) < 1e-12
            assert json.loads(group["report_json"][()])["events"] == data["runs"][0]["events"]
        figures = os.path.join(folder, "figures")
        result = run(analysis, "plot", runs[0], "--out", figures)  # one run keeps CI fast
        for name in FIGURES:  # the default formats: PNG and PDF
            for extension in ("png", "pdf"):
                path = os.path.join(figures, name + "." + extension)
                assert os.path.getsize(path) > 10000, "figure %s missing or empty" % path
            assert not os.path.exists(os.path.join(figures, name + ".svg"))
        print("plot: ok (%d files)" % len(result.stdout.split()))
        # SVG on request, its text kept as text: each fit line's legend gives the exponent with
        # its error as the report has them (%.3f of the JSON's values)
        svg = os.path.join(folder, "svg")
        run(analysis, "plot", runs[0], "--out", svg, "--formats", "svg")
        with open(os.path.join(svg, "analysis.json")) as f:
            plotted = json.load(f)["runs"][0]
        text = open(os.path.join(svg, "fig06_distributions.svg")).read()
        for key, symbol in (("energy_exponent", r"$\hat\kappa$"), ("kinetic_exponent", r"$\hat\varepsilon$")):
            fit = plotted[key]
            label = r"%s = %.3f $\pm$ %.3f" % (symbol, fit["exponent"], fit["error"])
            assert label in text, "fig06 legend lacks %r" % label
        text = open(os.path.join(svg, "fig07_conditional_averages.svg")).read()
        fit = plotted["gamma_fit"]
        label = r"$\hat\gamma$ = %.3f $\pm$ %.3f" % (fit["exponent"], fit["error"])
        assert label in text, "fig07 legend lacks %r" % label
        assert not os.path.exists(os.path.join(svg, "fig06_distributions.png"))
        print("plot --formats svg: ok (fit legends carry exponent and error)")
        # Two seeds of one sample: fig06 draws their pooled events with the pooled fits (the
        # script's fig06 alone, on the JSON that `gavel plot` writes, keeps this part short).
        second = os.path.join(folder, "D5kSc5-seed4.h5")
        run(synthetic, second, "--sample", "D5kSc5", "--seed", "4")
        pooled_json = os.path.join(folder, "pooled.json")
        run(analysis, "analyze", runs[0], second, "--details", "--format", "json", "--out", pooled_json,
            "--store", "none")
        with open(pooled_json) as f:
            report = json.load(f)
        group = report["pooled"]["groups"][0]
        assert group["fitted"] and group["runs"] == ["D5kSc5", "D5kSc5-seed4"], group["runs"]
        assert group["details"]["densities"]["energy_drop_rescaled"]["normalisation_count"] == group["events"]
        sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "analysis", "plot"))
        import gavel_plot
        gavel_plot.FORMATS[:] = ["svg"]
        entries = gavel_plot.pooled_entries(report, report["runs"])
        assert [e["name"] for e in entries] == ["pooled %s N %g sigma_x %g (2 runs, %d events)" % (
            group["preset"], group["particles"], group["confining_stress"], group["events"])]
        pooled_svg = os.path.join(folder, "pooled_svg")
        os.makedirs(pooled_svg)
        gavel_plot.fig_distributions(report, entries, pooled_svg, [])
        text = open(os.path.join(pooled_svg, "fig06_distributions.svg")).read()
        for key, symbol in (("energy_exponent", r"$\hat\kappa$"), ("kinetic_exponent", r"$\hat\varepsilon$")):
            fit = group[key]
            label = r"%s = %.3f $\pm$ %.3f" % (symbol, fit["exponent"], fit["error"])
            assert label in text, "fig06 legend lacks the pooled %r" % label
        assert "pooled " in text and "D5kSc5-seed4 fit" not in text
        print("plot of two seeds: ok (fig06 shows the pooled fits, kappa %.3f)" % group["kappa"])
        # A legend of one entry per run of many (40: 20 runs and their fits) must leave the
        # axes their size: inside them, such a legend squeezed a two-panel figure's axes to a
        # strip (constrained layout gave the legend the height). gavel_plot.legend puts it
        # below the axes and grows the figure.
        fig, axes = gavel_plot.plt.subplots(1, 2, figsize=(10, 4.2))
        for ax in axes:
            for k in range(40):
                ax.plot([1, 2], [k, k + 1], label="D2kFc5-seed%04d (cat.)" % k)
        fig.canvas.draw()
        alone = [ax.get_window_extent().height / fig.dpi for ax in axes]
        for ax in axes:
            gavel_plot.legend(ax, fontsize=7)
        fig.canvas.draw()
        heights = [ax.get_window_extent().height / fig.dpi for ax in axes]
        for ax in axes:  # the legend lies below the axes, not on them
            box = ax.get_legend().get_window_extent()
            assert box.y1 <= ax.get_window_extent().y0, (box, ax.get_window_extent())
        gavel_plot.plt.close(fig)
        assert min(heights) >= 0.8 * min(alone), (heights, alone)
        print("plot legend of 40 entries: ok (axes %.2f in tall, %.2f in without the legend)"
              % (min(heights), min(alone)))
        # No usable Python: a clear message and exit 2 before any work.
        result = run(analysis, "plot", runs[0], "--out", figures, "--python", "/nonexistent/python",
                     expect=2)
        assert "no Python that imports h5py" in result.stderr
    return 0


if __name__ == "__main__":
    sys.exit(main())
