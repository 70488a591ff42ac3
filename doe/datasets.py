"""Published data sets to check an analysis against (as `statsmodels.datasets` ships its own).

`YANG_EL_HAIK_PULL_OFF`: Yang & El-Haik, *Design for Six Sigma* (2003), Example 14.6 —
pull-off force (larger is better), L9 with factors A–D on columns 1–4, two noise levels per
run (N1, N2); the worked example of taguchi.md §6. Rows are runs 1–9.
"""

YANG_EL_HAIK_PULL_OFF: tuple[tuple[float, float], ...] = (
    (9.5, 20.0), (16.2, 24.2), (16.7, 23.3), (17.4, 23.2), (18.6, 27.5),
    (16.3, 22.5), (19.1, 24.3), (15.6, 23.2), (19.9, 22.6),
)  # fmt: skip
