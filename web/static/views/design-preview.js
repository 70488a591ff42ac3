// What POST /designs/preview answered: the array, why, its degrees of freedom, the column
// assignment and the run table.

import { h, sig, table } from "../ui.js";

export function designPreview(p, factors, units) {
  const cols = Object.entries(p.columns || {}).map(([k, v]) => `${k} → ${v}`);
  const ix = Object.entries(p.interaction_columns || {}).map(([k, v]) => `${k} → ${[].concat(v).join(", ")}`);
  const runs = p.runs || [];
  const names = runs.length ? Object.keys(runs[0].levels || {}) : factors.map((f) => f.name);
  return [
    h(
      "div.array-choice",
      h("div", h("div.big", { id: "preview-array" }, p.array || "—"), p.label && p.label !== p.array ? h("div.muted.small", p.label) : null),
      h(
        "dl.kv",
        h("dt", "runs"),
        h("dd", String(runs.length)),
        h("dt", "dof needed"),
        h("dd", { id: "preview-dof" }, String(p.dof_needed ?? "—")),
        h("dt", "error dof left"),
        h("dd", { id: "preview-error-dof" }, String(p.error_dof ?? "—")),
        cols.length ? [h("dt", "columns"), h("dd", cols.join(", "))] : null,
        ix.length ? [h("dt", "interaction columns"), h("dd", ix.join("; "))] : null,
        p.empty_columns?.length ? [h("dt", "empty columns"), h("dd", `${p.empty_columns.join(", ")} (they estimate error)`)] : null,
        Object.keys(p.dummy_levels || {}).length ? [h("dt", "dummy levels"), h("dd", JSON.stringify(p.dummy_levels))] : null,
        Object.keys(p.merged_columns || {}).length ? [h("dt", "merged columns"), h("dd", JSON.stringify(p.merged_columns))] : null,
      ),
    ),
    p.reason ? h("p.reason", { id: "preview-reason" }, "Why: ", p.reason) : null,
    (p.notes || []).map((n) => h("p.hint", typeof n === "string" ? n : JSON.stringify(n))),
    Number(p.error_dof) === 0 ? h("p.alert.warn", "No degrees of freedom are left for error: the ANOVA will need pooling to give F and p.") : null,
    table(
      ["Run", ...names.map((n) => `${n}${units[n] ? ` (${units[n]})` : ""}`)],
      runs.map((r) => h("tr", h("td", String(r.number)), names.map((n) => h("td.num", sig(r.levels?.[n]))))),
      { class: "run-table compact" },
    ),
  ];
}
