// Confirmation runs at the predicted optimum and their verdict (taguchi.md §5).

import { api } from "../api.js";
import { badge, errorBox, h, num, sig, table, toast } from "../ui.js";
import { confirmationRuns } from "./study-data.js";

export function confirmationPanel(study, settings, reload, analysis = null) {
  const c = study.confirmation;
  const runs = confirmationRuns(study);
  const count = h("input.narrow-input", { type: "number", min: "1", max: "50", step: "1", value: "1", id: "confirm-replicates", "aria-label": "Confirmation runs" });
  const errors = h("div.form-errors");
  const saturated = analysis && analysis.optimum && typeof analysis.optimum.confirmation_ci_half_width !== "number";
  const button = h(
    "button.primary",
    {
      type: "button",
      id: "confirm",
      disabled: Boolean(saturated),
      onclick: async () => {
        button.disabled = true;
        errors.replaceChildren();
        const pool = settings.pool === "pick" ? [...settings.picked].join(",") || "none" : settings.pool;
        try {
          await api(`/studies/${encodeURIComponent(study.id)}/confirm`, {
            method: "POST",
            body: { replicates: Number(count.value) || 1, pool, on: settings.on, alpha: settings.alpha },
          });
          toast("Confirmation runs queued at the optimum");
          reload();
        } catch (err) {
          errors.append(errorBox(err, "Confirmation"));
        } finally {
          button.disabled = false;
        }
      },
    },
    c ? "Add confirmation runs" : "Run confirmation at the optimum",
  );
  const verdict = c
    ? h(
        "dl.kv",
        h("dt", "levels"),
        h("dd", Object.entries(c.levels || {}).map(([k, v]) => `${k} = ${sig(v)}`).join(", ")),
        h("dt", "predicted S/N"),
        h("dd", `${num(c.predicted_sn, 2)} dB`),
        h("dt", "confirmation interval"),
        h("dd", Array.isArray(c.interval) ? `${num(c.interval[0], 2)} … ${num(c.interval[1], 2)} dB` : "—", c.runs_at_levels ? ` (${c.runs_at_levels} run(s) at these levels)` : ""),
        h("dt", "observed S/N"),
        h("dd", { id: "observed-sn" }, c.observed_sn === null || c.observed_sn === undefined ? "pending" : `${num(c.observed_sn, 2)} dB`),
        h("dt", "verdict"),
        h(
          "dd",
          { id: "verdict" },
          h("span.verdict", { class: `v-${c.verdict}` }, c.verdict === "inside" ? "inside the interval: the additive model holds" : c.verdict === "outside" ? "outside the interval: interactions or a missing factor" : "pending"),
        ),
      )
    : h("p.hint", "Queue runs at the predicted optimum; their observed S/N is checked against the confirmation interval (additivity check).");
  return h(
    "section.card#confirmation",
    h("h2", "Confirmation"),
    verdict,
    runs.length
      ? table(
          ["Run", "Status", "Observations"],
          runs.map((r) => h("tr", h("td", String(r.number)), h("td", badge(r.status)), h("td.num", (r.observations || []).map((o) => sig(o.value, 5)).join(", ") || "—"))),
          { class: "compact" },
        )
      : null,
    study.mode === "measured" && runs.length ? h("p.hint", "Enter the confirmation cuts' observations under Measured data.") : null,
    saturated ? h("p.alert.warn", "The current analysis has no error variance: pool terms above before confirming.") : null,
    h("div.row.inline", h("label.row.inline", "runs", count), button),
    errors,
  );
}
