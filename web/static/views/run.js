// Run detail: force–time plot with the steady window, machined-surface profile with its mean
// line and Ra, the chip snapshot, the results and the run's health and timing.

import { api, BASE } from "../api.js";
import * as charts from "../charts.js";
import { ACTIVE, badge, clear, date, duration, errorBox, h, progressBar, sci, sig, table } from "../ui.js";

export function parseCsv(text) {
  const lines = text.trim().split(/\r?\n/);
  const head = lines.shift().split(",").map((s) => s.trim());
  const cols = Object.fromEntries(head.map((k) => [k, []]));
  for (const line of lines) {
    const cells = line.split(",");
    head.forEach((k, i) => {
      const v = cells[i] === undefined || cells[i] === "" ? null : Number(cells[i]);
      cols[k].push(Number.isFinite(v) ? v : null);
    });
  }
  return cols;
}

const HEALTH = [
  ["steps", "time steps", "", (v) => sig(v, 8)],
  ["particles", "particles", "", (v) => sig(v, 8)],
  ["dt_min_s", "Δt min", "s", sci],
  ["dt_max_s", "Δt max", "s", sci],
  ["wall_s", "wall time", "", (v) => (v >= 60 ? `${duration(v)} (${sig(v, 4)} s)` : `${sig(v, 3)} s`)],
  ["compile_s", "compile time", "s", (v) => sig(v, 3)],
  ["pu_per_s", "particle updates per second", "1/s", sci],
  ["nan_count", "NaN/Inf count", "", (v) => String(v)],
  ["max_penetration_um", "max tool penetration", "µm", (v) => sig(v, 3)],
  ["particles_lost", "particles lost", "", (v) => String(v)],
  ["particles_eroded", "particles eroded (detached fragments removed)", "", (v) => String(v)],
];

const RESULTS = [
  ["forces", "fc_n_per_mm", "cutting force F_c", "N/mm", 4],
  ["forces", "fc_std_n_per_mm", "F_c scatter (σ)", "N/mm", 3],
  ["forces", "ft_n_per_mm", "thrust force F_t", "N/mm", 4],
  ["forces", "ft_std_n_per_mm", "F_t scatter (σ)", "N/mm", 3],
  ["forces", "fc_n", "F_c over the width", "N", 4],
  ["forces", "ft_n", "F_t over the width", "N", 4],
  ["surface", "ra_um", "Ra", "µm", 3],
  ["surface", "rq_um", "Rq", "µm", 3],
  ["surface", "rz_um", "Rz", "µm", 3],
  ["surface", "ra_nominal_um", "Ra from the nominal line", "µm", 3],
  ["surface", "outliers_removed", "outliers removed", "", 3],
  ["chip", "thickness_mm", "chip thickness", "mm", 4],
  ["chip", "compression_ratio", "chip compression ratio", "", 3],
  ["chip", "shear_angle_deg", "shear angle", "°", 3],
  ["chip", "segmented", "segmented chip", "", 0],
  ["chip", "detached_pct", "chip broken off (not bonded to the workpiece)", "%", 3],
  ["temperatures", "max_chip_k", "max chip temperature", "K", 4],
  ["temperatures", "max_tool_contact_k", "max tool-contact temperature", "K", 4],
  ["energy", "tool_work_j_per_mm", "tool work", "J/mm", 3],
  ["energy", "balance_error_pct", "energy balance error", "%", 3],
  ["energy", "plastic_work_j_per_mm", "plastic work", "J/mm", 3],
  ["energy", "elastic_stored_j_per_mm", "elastic energy stored", "J/mm", 3],
  ["energy", "eroded_j_per_mm", "energy carried off by eroded fragments", "J/mm", 3],
  ["energy", "unaccounted_internal_j_per_mm", "internal energy from no physical term (artificial stress)", "J/mm", 3],
];

// the tier's expected F_c error (solver/outputs/accuracy.py): measured against finer runs, or
// none, with the reason
function accuracyNote(a) {
  const figure = typeof a.expected_fc_error_pct === "number" ? `about ±${sig(a.expected_fc_error_pct, 3)} % on F_c` : "no expected-error figure";
  return h("p.hint#accuracy", h("strong", `Accuracy of the ${a.tier} tier: ${figure}.`), ` ${a.basis || ""}`);
}

function valueText(v, digits) {
  if (typeof v === "boolean") return v ? "yes" : "no";
  if (v === null || v === undefined) return "—";
  return typeof v === "number" ? sig(v, digits) : String(v);
}

export function renderRun(root, id) {
  let alive = true;
  let timer = null;
  let drawn = false;
  let objectUrl = null;
  const head = h("div.run-head");
  const body = h("div.run-body");
  clear(root, head, body);
  body.append(h("p.muted", "Loading the run…"));
  let study = null;

  const paintHead = (run) => {
    const factors = Object.fromEntries((study?.factors || []).map((f) => [f.name, f]));
    const levels = Object.entries(run.levels || {})
      .map(([k, v]) => `${k}${factors[k]?.parameter ? ` (${factors[k].parameter})` : ""} = ${sig(v)}${factors[k]?.unit ? ` ${factors[k].unit}` : ""}`)
      .join(", ");
    clear(
      head,
      h(
        "div.head-row",
        h(
          "div",
          h("p.crumbs", h("a", { href: `#/studies/${encodeURIComponent(run.study_id)}` }, `← ${study?.name || `study ${run.study_id}`}`)),
          h("h1", `Run ${run.number ?? id}`, run.replicate ? ` · replicate ${run.replicate}` : ""),
          levels ? h("p.muted", levels) : null,
        ),
        h("div.actions", badge(run.status), ACTIVE.has(run.status) ? progressBar(run.progress, run.status) : null, ACTIVE.has(run.status) ? h("span.muted", `ETA ${duration(run.eta_s)}`) : null),
      ),
    );
  };

  async function drawFinished(run) {
    const result = run.result || {};
    const health = run.health || result.health || {};
    const forcePlot = h("div.plot#force-plot");
    const profilePlot = h("div.plot#profile-plot");
    const snap = h("figure.snapshot#snapshot", h("p.muted", "Loading the snapshot…"));
    const enc = encodeURIComponent(id);
    const resultRows = RESULTS.filter(([g, k]) => result[g]?.[k] !== undefined).map(([g, k, label, unit, d]) =>
      h("tr", h("th", { scope: "row" }, label), h("td.num", valueText(result[g][k], d)), h("td.unit", unit)),
    );
    const win = result.forces?.steady_window_s;
    clear(
      body,
      h(
        "section.card",
        h("h2", "Forces"),
        forcePlot,
        Array.isArray(win) ? h("p.hint", `Steady window ${sig(win[0] * 1e6, 4)}–${sig(win[1] * 1e6, 4)} µs (shaded); dashed lines are the steady means.`) : null,
        h("p.small", h("a", { href: `${BASE}/runs/${enc}/forces.csv`, download: `run-${id}-forces.csv` }, "forces.csv")),
      ),
      h(
        "div.two-col",
        h(
          "section.card",
          h("h2", "Machined surface"),
          h(
            "p.ra#profile-ra",
            typeof result.surface?.ra_um === "number"
              ? [
                  `Ra = ${sig(result.surface.ra_um, 3)} µm`,
                  typeof result.surface.rz_um === "number" ? ` · Rz = ${sig(result.surface.rz_um, 3)} µm` : "",
                  result.surface.evaluation_length_mm ? ` over ${sig(result.surface.evaluation_length_mm, 3)} mm` : "",
                  " (least-squares mean line, dashed)",
                ]
              : "Ra not computed for this run",
          ),
          profilePlot,
          result.surface?.note ? h("p.hint", `Solver note: ${result.surface.note}`) : null,
          h("p.small", h("a", { href: `${BASE}/runs/${enc}/surface.csv`, download: `run-${id}-surface.csv` }, "surface.csv")),
        ),
        h("section.card", h("h2", "Chip (equivalent plastic strain)"), snap),
      ),
      h(
        "div.two-col",
        h(
          "section.card",
          h("h2", "Results"),
          table(["Quantity", "Value", "Unit"], resultRows, { class: "kv-table" }),
          result.accuracy ? accuracyNote(result.accuracy) : null,
        ),
        h(
          "section.card#health",
          h("h2", "Health and timing"),
          table(
            ["Check", "Value", "Unit"],
            [
              ...HEALTH.filter(([k]) => health[k] !== undefined).map(([k, label, unit, fmt]) =>
                h("tr", { class: (k === "nan_count" || k === "particles_lost") && Number(health[k]) > 0 ? "bad" : "" }, h("th", { scope: "row" }, label), h("td.num", health[k] === null ? "—" : fmt(health[k])), h("td.unit", unit)),
              ),
              ...[
                ["started", date(run.started_at)],
                ["finished", date(run.finished_at)],
                ["attempts", run.attempts ?? "—"],
              ].map(([label, v]) => h("tr", h("th", { scope: "row" }, label), h("td.num", String(v)), h("td.unit"))),
            ],
            { class: "kv-table" },
          ),
          result.tier ? h("p.hint", `tier ${result.tier}`) : null,
        ),
      ),
    );
    const jobs = [
      api(`/runs/${enc}/forces.csv`, { as: "text" }).then((t) => charts.forces(forcePlot, parseCsv(t), win, result.forces)).catch((err) => forcePlot.replaceWith(errorBox(err, "Force series"))),
      api(`/runs/${enc}/surface.csv`, { as: "text" })
        .then((t) => {
          const prof = parseCsv(t);
          const points = (prof.x_mm || []).length;
          if (points < 2) {
            profilePlot.replaceWith(
              h("p.alert.warn#profile-empty", `${points ? "One profile point only" : "No profile points"}: ${result.surface?.note || "the run left no machined surface behind the tool"}.`),
            );
            return null;
          }
          return charts.profile(profilePlot, prof);
        })
        .catch((err) => profilePlot.replaceWith(errorBox(err, "Surface profile"))),
      api(`/runs/${enc}/snapshot.png`, { as: "blob" })
        .then((blob) => {
          if (!alive) return;
          objectUrl = URL.createObjectURL(blob);
          clear(snap, h("img", { src: objectUrl, alt: `Chip formation at the end of run ${run.number}: equivalent plastic strain`, id: "snapshot-img" }), h("figcaption.small.muted", "Equivalent plastic strain at the end of the cut"));
        })
        .catch((err) => clear(snap, errorBox(err, "Snapshot"))),
    ];
    await Promise.all(jobs);
  }

  async function load() {
    clearTimeout(timer);
    let run;
    try {
      run = await api(`/runs/${encodeURIComponent(id)}`);
    } catch (err) {
      if (!alive) return;
      clear(body, errorBox(err, `Could not load run ${id}`));
      timer = setTimeout(load, 5000);
      return;
    }
    if (!alive) return;
    if (!study && run.study_id !== undefined) {
      // the study gives the factors' parameters and units; the page works without it
      study = await api(`/studies/${encodeURIComponent(run.study_id)}`).catch(() => null);
      if (!alive) return;
    }
    paintHead(run);
    if (run.status === "done") {
      if (!drawn) {
        drawn = true;
        await drawFinished(run);
      }
      return;
    }
    if (run.status === "failed") {
      const d = run.diagnosis || run.result?.diagnosis || {};
      clear(
        body,
        h(
          "section.card",
          h("h2", "The run failed"),
          h("p.error-text", d.message || run.error || "no diagnosis recorded"),
          d.check ? table(["check", "time", "step", "where"], [h("tr", h("td", d.check), h("td", `${sci(d.time_s)} s`), h("td", String(d.step ?? "—")), h("td", d.where ? `particle ${d.where.particle} at (${sig(d.where.x_mm)}, ${sig(d.where.y_mm)}) mm` : "—"))]) : null,
        ),
      );
      return;
    }
    clear(body, h("section.card", h("h2", "Waiting for the result"), progressBar(run.progress, run.status), h("p.muted", `Status ${run.status}; this page updates every 2 s.`)));
    if (ACTIVE.has(run.status) || run.status === "pending") timer = setTimeout(load, 2000);
  }

  load();
  return () => {
    alive = false;
    clearTimeout(timer);
    if (objectUrl) URL.revokeObjectURL(objectUrl);
  };
}
