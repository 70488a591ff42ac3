// Results: S/N and mean response tables, main-effects and interaction plots, the ANOVA table
// with raw and pure contributions, pooling, the optimum with its interval, confirmation.

import { api } from "../api.js";
import * as charts from "../charts.js";
import { clear, errorBox, h, num, notice, sig, table } from "../ui.js";
import { confirmationPanel } from "./confirm.js";
import { allObserved, factorList, runMean, studyRuns } from "./study-data.js";

function obsSignature(study) {
  return studyRuns(study)
    .map((r) => (r.observations || []).map((o) => o.value).join(","))
    .join("|");
}

function snList(analysis) {
  return (analysis.sn_per_run || []).map((v) => (v && typeof v === "object" ? (v.sn ?? v.value) : v));
}

// Mean of `values` per (level of A, level of B) cell, for the interaction plot.
function cellMeans(runs, fa, fb, values) {
  const sums = fa.levels.map(() => fb.levels.map(() => [0, 0]));
  runs.forEach((r, k) => {
    const i = fa.levels.findIndex((v) => String(v) === String(r.levels?.[fa.name]));
    const j = fb.levels.findIndex((v) => String(v) === String(r.levels?.[fb.name]));
    if (i < 0 || j < 0 || !Number.isFinite(values[k])) return;
    sums[i][j][0] += values[k];
    sums[i][j][1] += 1;
  });
  return sums.map((row) => row.map(([s, n]) => (n ? s / n : null)));
}

// One number of decimals for a whole table: about five significant digits at its largest value.
function tableDigits(tables) {
  const all = Object.values(tables).flatMap((t) => t.means || []).filter(Number.isFinite);
  const big = Math.max(1e-12, ...all.map(Math.abs));
  return Math.max(0, Math.min(4, 4 - Math.floor(Math.log10(big))));
}

function responseTable(kind, factors, tables, unit) {
  const maxLevels = Math.max(...factors.map((f) => f.levels.length));
  const digits = kind === "sn" ? 2 : tableDigits(tables);
  const rows = [];
  for (let l = 0; l < maxLevels; l++) {
    rows.push(
      h(
        "tr",
        h("th", { scope: "row" }, `Level ${l + 1}`),
        factors.map((f) => {
          const t = tables[f.name] || {};
          const m = t.means?.[l];
          const best = kind === "sn" && Number.isFinite(m) && m === Math.max(...(t.means || []).filter(Number.isFinite));
          return h("td.num", { class: best ? "best" : "", title: f.levels[l] !== undefined ? `${f.name} = ${sig(f.levels[l])}${f.unit ? ` ${f.unit}` : ""}` : "" }, m === undefined ? "" : num(m, digits));
        }),
      ),
    );
  }
  const foot = [
    h("tr", h("th", { scope: "row" }, "Delta"), factors.map((f) => h("td.num", num(tables[f.name]?.delta, digits)))),
    h("tr", h("th", { scope: "row" }, "Rank"), factors.map((f) => h("td.num.rank", String(tables[f.name]?.rank ?? "—")))),
  ];
  return table(["", ...factors.map((f) => f.name)], rows, {
    class: `response-table ${kind}`,
    caption: kind === "sn" ? "S/N ratio (dB): mean per level" : `Mean response${unit ? ` (${unit})` : ""}: mean per level`,
    foot,
  });
}

function anovaTable(anova, alpha) {
  const rows = (anova.rows || []).map((r) => {
    const negative = Number(r.pure_contribution_pct) < 0;
    return h(
      "tr",
      { class: r.pooled ? "pooled" : "", dataset: { source: r.source } },
      h("th", { scope: "row" }, r.source, r.pooled ? h("span.tag", "pooled") : null),
      h("td.num", String(r.dof ?? "—")),
      h("td.num", num(r.ss, 4)),
      h("td.num", num(r.ms, 4)),
      h("td.num", r.pooled ? "" : num(r.f, 3)),
      h("td.num", { class: Number(r.p) < alpha && !r.pooled ? "signif" : "" }, r.pooled ? "" : typeof r.p === "number" && r.p < 1e-4 ? "< 0.0001" : num(r.p, 4)),
      h("td.num", num(r.contribution_pct, 2)),
      h("td.num", { class: negative ? "negative" : "", title: negative ? "negative pure SS: a candidate for pooling" : "" }, r.pooled ? "" : num(r.pure_contribution_pct, 2), negative ? h("span.tag.warn", "pool") : null),
    );
  });
  const e = anova.error || {};
  const t = anova.total || {};
  const totalSS = Number(t.ss);
  const errorRaw = Number.isFinite(Number(e.ss)) && totalSS ? (100 * Number(e.ss)) / totalSS : null;
  const foot = [
    h(
      "tr.error-row",
      h("th", { scope: "row" }, "Error", Number(e.dof) ? "" : h("span.tag", "no dof")),
      h("td.num", String(e.dof ?? "—")),
      h("td.num", num(e.ss, 4)),
      h("td.num", num(e.ms, 4)),
      h("td"),
      h("td"),
      h("td.num", num(errorRaw, 2)),
      h("td.num", num(e.pure_contribution_pct, 2)),
    ),
    h("tr.total-row", h("th", { scope: "row" }, "Total"), h("td.num", String(t.dof ?? "—")), h("td.num", num(t.ss, 4)), h("td"), h("td"), h("td"), h("td.num", "100.00"), h("td.num", "100.00")),
  ];
  return table(
    ["Source", "dof", "SS", "V (MS)", "F", "p", "Contribution % (raw)", "Contribution % (pure)"],
    rows,
    { class: "anova", foot },
  );
}

function notesOf(anova, analysis) {
  const out = [];
  for (const obj of [analysis, anova]) {
    for (const key of ["note", "notes", "pool_rule", "pooling_rule", "warning", "warnings", "message"]) {
      let v = obj?.[key];
      if (typeof v === "string" && key.includes("rule")) v = `Pooling rule: ${v}`;
      if (typeof v === "string" && v) out.push(v);
      else if (Array.isArray(v)) out.push(...v.filter((x) => typeof x === "string"));
    }
    const pooling = obj?.pooling;
    if (pooling && typeof pooling === "object") {
      const names = pooling.pooled || pooling.terms;
      out.push(`Pooled${pooling.rule ? ` by ${pooling.rule}` : ""}: ${Array.isArray(names) && names.length ? names.join(", ") : "none"}`);
    } else if (typeof pooling === "string") out.push(pooling);
  }
  return [...new Set(out)];
}

function optimumPanel(study, analysis, factors) {
  const o = analysis.optimum || {};
  const unit = Object.fromEntries(factors.map((f) => [f.name, f.unit]));
  const onSn = (o.quantity || "sn") === "sn";
  const eta = Number(o.predicted ?? o.predicted_sn ?? o.predicted_mean);
  const u = onSn ? "dB" : study.response?.unit || "";
  const ci = typeof o.ci_half_width === "number" ? o.ci_half_width : NaN;
  const cci = typeof o.confirmation_ci_half_width === "number" ? o.confirmation_ci_half_width : NaN;
  const back = o.predicted_response && typeof o.predicted_response === "object" ? o.predicted_response : null;
  const band = (w) => (Number.isFinite(w) ? `±${num(w, 2)} ${u}  (${num(eta - w, 2)} … ${num(eta + w, 2)})` : "— (no error variance: pool terms)");
  return h(
    "div.optimum",
    table(
      ["Factor", "Best level"],
      Object.entries(o.levels || {}).map(([k, v]) => h("tr", { dataset: { factor: k } }, h("th", { scope: "row" }, k), h("td.num", `${sig(v)}${unit[k] ? ` ${unit[k]}` : ""}`))),
      { class: "compact" },
    ),
    h(
      "dl.kv.optimum-kv",
      h("dt", onSn ? "predicted S/N η̂" : "predicted mean"),
      h("dd", { id: "predicted-sn" }, `${num(eta, 2)} ${u}`),
      h("dt", `confidence interval (α = ${sig(o.alpha ?? analysis.alpha ?? 0.05)})`),
      h("dd", { id: "ci" }, band(ci)),
      h("dt", `interval for ${o.confirmation_runs ?? 1} confirmation run(s)`),
      h("dd", { id: "confirmation-ci" }, band(cci)),
      o.n_eff !== undefined && o.n_eff !== null ? [h("dt", "n_eff"), h("dd", num(o.n_eff, 3))] : null,
      o.terms_used ? [h("dt", "terms in the prediction"), h("dd", o.terms_used.join(", ") || "none")] : null,
      back && Number.isFinite(Number(back.value))
        ? [h("dt", `back-transformed (${back.quantity || "response"})`), h("dd", { title: back.convention || "" }, sig(back.value, 4))]
        : null,
      back && Number.isFinite(Number(back.mean_at_optimum)) ? [h("dt", "mean response at the optimum"), h("dd", sig(back.mean_at_optimum, 4))] : null,
    ),
    (o.notes || []).length ? h("div", o.notes.map((n) => h("p.hint", n))) : null,
  );
}

/** Renders into `root`; returns {update(study), dispose()} for the study page's polling. */
export function renderResults(root, initialStudy, reload) {
  let study = initialStudy;
  const settings = { on: "sn", pool: "none", picked: new Set(), alpha: 0.05 };
  let signature = obsSignature(initialStudy);
  let lastAnalysis = null;
  let seq = 0;
  const controls = h("form.controls.card", { onsubmit: (ev) => ev.preventDefault() });
  const out = h("div.results-out", { "aria-live": "polite" });
  clear(root, controls, out);

  const terms = () => [...factorList(study).map((f) => f.name), ...(study.interactions || []).map(([a, b]) => `${a}×${b}`)];

  function paintControls() {
    const radio = (name, value, label, checked, onchange) =>
      h("label.radio", h("input", { type: "radio", name, value, checked, onchange }), label);
    clear(
      controls,
      h(
        "div.row.inline",
        h("span.lbl", "Analyse"),
        radio("on", "sn", "S/N ratios", settings.on === "sn", () => set({ on: "sn" })),
        radio("on", "raw", "raw observations", settings.on === "raw", () => set({ on: "raw" })),
      ),
      h(
        "div.row.inline",
        h("span.lbl", "Pooling"),
        radio("pool", "none", "none", settings.pool === "none", () => set({ pool: "none" })),
        radio("pool", "auto", "auto", settings.pool === "auto", () => set({ pool: "auto" })),
        radio("pool", "pick", "pick terms:", settings.pool === "pick", () => set({ pool: "pick" })),
        terms().map((t) =>
          h(
            "label.check",
            h("input", {
              type: "checkbox",
              name: "pool-term",
              value: t,
              checked: settings.picked.has(t),
              onchange: (ev) => {
                if (ev.target.checked) settings.picked.add(t);
                else settings.picked.delete(t);
                set({ pool: "pick" });
              },
            }),
            t,
          ),
        ),
      ),
      h(
        "label.row.inline",
        h("span.lbl", "α"),
        h("input.narrow-input", {
          type: "number",
          min: "0.001",
          max: "0.5",
          step: "0.01",
          value: String(settings.alpha),
          id: "alpha",
          onchange: (ev) => {
            const a = Number(ev.target.value);
            if (a > 0 && a < 1) set({ alpha: a });
          },
        }),
      ),
    );
  }

  function set(change) {
    Object.assign(settings, change);
    paintControls();
    load();
  }

  function poolParam() {
    if (settings.pool === "pick") return settings.picked.size ? [...settings.picked].join(",") : "none";
    return settings.pool;
  }

  async function load() {
    if (!allObserved(study)) {
      const runs = studyRuns(study);
      const have = runs.filter((r) => (r.observations || []).length).length;
      clear(
        out,
        notice(
          `The analysis needs an observation for every run: ${have} of ${runs.length} runs have one. ` +
            (study.mode === "measured" ? "Enter them under Measured data." : "It appears when the runs finish."),
        ),
      );
      return;
    }
    const mine = ++seq;
    out.classList.add("loading");
    let analysis;
    try {
      analysis = await api(`/studies/${encodeURIComponent(study.id)}/analysis`, {
        query: { on: settings.on, pool: poolParam(), alpha: settings.alpha },
      });
    } catch (err) {
      if (mine !== seq) return;
      out.classList.remove("loading");
      clear(out, errorBox(err, "The analysis failed"));
      return;
    }
    if (mine !== seq) return;
    out.classList.remove("loading");
    paint(analysis);
  }

  function paint(analysis) {
    lastAnalysis = analysis;
    charts.purge(out);
    const factors = factorList(study);
    const runs = studyRuns(study);
    const sn = snList(analysis);
    const unit = study.response?.unit || "";
    const means = runs.map(runMean);
    const rt = analysis.response_tables || {};
    const anova = analysis.anova || {};
    const grandSn = sn.length ? sn.reduce((a, b) => a + b, 0) / sn.length : null;
    const grandMean = means.length ? means.reduce((a, b) => a + (b ?? 0), 0) / means.length : null;

    const meanDigits = tableDigits({ runs: { means } });
    const perRun = table(
      ["Run", ...factors.map((f) => `${f.name}${f.unit ? ` (${f.unit})` : ""}`), "Observations", "Mean", "S/N (dB)"],
      runs.map((r, k) =>
        h(
          "tr",
          { dataset: { run: String(r.number) } },
          h("th", { scope: "row" }, String(r.number)),
          factors.map((f) => h("td.num", sig(r.levels?.[f.name]))),
          h("td.num", (r.observations || []).map((o) => sig(o.value, 5)).join(", ")),
          h("td.num", num(means[k], meanDigits)),
          h("td.num.sn", num(sn[k], 2)),
        ),
      ),
      { class: "per-run" },
    );

    const snPlot = h("div.plot#main-effects-sn");
    const meanPlot = h("div.plot#main-effects-mean");
    const ixPlots = (study.interactions || []).map(() => h("div.plot.ix-plot"));
    const ixFigures = (study.interactions || []).map(([a, b], k) => h("figure.ix", h("figcaption", `${a}×${b} (${settings.on === "sn" ? "S/N" : "mean"} per level combination)`), ixPlots[k]));
    const contribPlot = h("div.plot#contribution-chart");
    const notes = notesOf(anova, analysis);
    const eDof = Number(anova.error?.dof);

    clear(
      out,
      h("section.card", h("h2", "Signal-to-noise per run"), perRun),
      h(
        "section.card",
        h("h2", "Response tables"),
        h("div.two-col", rt.sn ? responseTable("sn", factors, rt.sn) : null, rt.mean ? responseTable("mean", factors, rt.mean, unit) : null),
        h("p.hint", "Best S/N level per factor highlighted; Delta = max − min; rank 1 = largest Delta."),
      ),
      h("section.card", h("h2", "Main effects"), h("h3", "S/N ratio (dB)"), snPlot, h("h3", "Mean response"), meanPlot),
      ixPlots.length ? h("section.card", h("h2", "Interactions"), h("div.ix-grid", ixFigures)) : null,
      h(
        "section.card#anova",
        h("h2", `ANOVA on ${settings.on === "sn" ? "S/N ratios" : "raw observations"}`),
        eDof === 0 || !Number.isFinite(eDof)
          ? notice("The array is saturated (no error degrees of freedom): F and p need pooled terms. Pick the smallest terms to pool.", "warn")
          : null,
        notes.map((n) => h("p.hint", n)),
        anovaTable(anova, settings.alpha),
        h("h3", "Percentage contribution"),
        contribPlot,
      ),
      h("section.card#optimum", h("h2", "Optimum"), optimumPanel(study, analysis, factors)),
      confirmationPanel(study, settings, reload, analysis),
    );

    const draws = [];
    if (rt.sn) draws.push(charts.mainEffects(snPlot, factors, rt.sn, "S/N (dB)", grandSn));
    if (rt.mean) draws.push(charts.mainEffects(meanPlot, factors, rt.mean, `mean${unit ? ` (${unit})` : ""}`, grandMean));
    (study.interactions || []).forEach(([a, b], k) => {
      const fa = factors.find((f) => f.name === a);
      const fb = factors.find((f) => f.name === b);
      if (!fa || !fb) return;
      const values = settings.on === "sn" ? sn : means;
      draws.push(charts.interaction(ixPlots[k], fa, fb, cellMeans(runs, fa, fb, values), settings.on === "sn" ? "S/N (dB)" : "mean"));
    });
    const rows = anova.rows || [];
    const sources = [...rows.filter((r) => !r.pooled).map((r) => r.source), "error"];
    const raw = [...rows.filter((r) => !r.pooled).map((r) => r.contribution_pct), anova.total?.ss ? (100 * (anova.error?.ss ?? 0)) / anova.total.ss : null];
    const pure = [...rows.filter((r) => !r.pooled).map((r) => r.pure_contribution_pct), anova.error?.pure_contribution_pct];
    draws.push(charts.contributions(contribPlot, sources, raw, pure));
    Promise.all(draws).catch((err) => out.prepend(errorBox(err, "A chart could not be drawn")));
  }

  paintControls();
  load();
  return {
    update(next) {
      study = next;
      const sig2 = obsSignature(study);
      if (sig2 !== signature) {
        signature = sig2;
        load();
      }
      const panel = out.querySelector("#confirmation");
      if (panel) panel.replaceWith(confirmationPanel(study, settings, reload, lastAnalysis));
    },
    dispose() {
      seq++;
    },
  };
}
