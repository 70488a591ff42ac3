// Measured data: a runs × replicates grid to type into or paste a spreadsheet block into
// (tab, comma or newline separated); saved per run with PUT /studies/{id}/runs/{n}/observations.

import { api } from "../api.js";
import { clear, errorBox, h, sig, toast } from "../ui.js";
import { everyRun, factorList, isConfirmation, replicateCount } from "./study-data.js";

// A pasted block → rows of cells. Tabs or commas split cells (a spreadsheet copies tabs;
// a comma list also works), newlines split rows; blank trailing lines are dropped.
export function parseBlock(text) {
  const lines = String(text).replace(/\r\n?/g, "\n").split("\n");
  while (lines.length && lines.at(-1).trim() === "") lines.pop();
  return lines.map((line) => line.split(/\t|,|;/).map((c) => c.trim()));
}

function parseValue(text) {
  const t = String(text).trim().replace(/\u2212/g, "-");
  if (t === "") return null;
  const x = Number(t);
  return Number.isFinite(x) ? x : NaN;
}

export function measuredGrid(study, reload) {
  const factors = factorList(study);
  const runs = everyRun(study);
  const reps = Math.max(replicateCount(study), ...runs.map((r) => (r.observations || []).length));
  const cells = []; // cells[row][rep] = <input>
  const rowStatus = [];

  const body = runs.map((r, i) => {
    const obs = (r.observations || []).slice().sort((a, b) => (a.replicate ?? 0) - (b.replicate ?? 0));
    cells[i] = [];
    const inputs = [];
    for (let k = 0; k < reps; k++) {
      const value = obs[k]?.value;
      const input = h("input.cell", {
        type: "text",
        inputmode: "decimal",
        value: value === undefined || value === null ? "" : String(value),
        "aria-label": `Run ${r.number} replicate ${k + 1}`,
        dataset: { row: String(i), rep: String(k) },
        oninput: () => markDirty(i),
        onpaste: (ev) => onPaste(ev, i, k),
        onkeydown: (ev) => onKey(ev, i, k),
      });
      cells[i][k] = input;
      inputs.push(h("td.cell-td", input));
    }
    rowStatus[i] = h("td.row-status.small", obs.length ? h("span.muted", obs[0].source === "measured" ? "saved" : obs[0].source || "saved") : "");
    return h(
      "tr",
      { dataset: { run: String(r.number) } },
      h("th", { scope: "row" }, String(r.number), isConfirmation(r) ? h("span.tag", "confirm") : null),
      factors.map((f) => h("td.num", sig(r.levels?.[f.name]))),
      inputs,
      rowStatus[i],
    );
  });

  const dirty = new Set();
  const markDirty = (i) => {
    dirty.add(i);
    clear(rowStatus[i], h("span.pending-text", "not saved"));
  };

  function onPaste(ev, row, rep) {
    const text = ev.clipboardData?.getData("text/plain") ?? "";
    const block = parseBlock(text);
    if (block.length === 1 && block[0].length === 1) return; // one value: let the input take it
    ev.preventDefault();
    let clipped = false;
    block.forEach((line, di) => {
      line.forEach((value, dk) => {
        const target = cells[row + di]?.[rep + dk];
        if (!target) {
          if (value !== "") clipped = true;
          return;
        }
        target.value = value;
        markDirty(row + di);
      });
    });
    if (clipped) toast("Some pasted values fell outside the grid and were left out", "warn");
  }

  function onKey(ev, row, rep) {
    const moves = { ArrowUp: [-1, 0], ArrowDown: [1, 0], Enter: [1, 0] };
    const m = moves[ev.key];
    if (!m) return;
    const target = cells[row + m[0]]?.[rep + m[1]];
    if (target) {
      ev.preventDefault();
      target.focus();
      target.select();
    }
  }

  const errors = h("div.form-errors");
  const save = h("button.primary", { type: "button", id: "save-observations", onclick: saveAll }, "Save observations");

  async function saveAll() {
    errors.replaceChildren();
    const jobs = [];
    for (const i of [...dirty].sort((a, b) => a - b)) {
      const values = cells[i].map((c) => parseValue(c.value));
      const bad = values.findIndex((v) => Number.isNaN(v));
      if (bad >= 0) {
        clear(rowStatus[i], h("span.field-error", `replicate ${bad + 1}: not a number`));
        cells[i][bad].setAttribute("aria-invalid", "true");
        continue;
      }
      const present = values.filter((v) => v !== null);
      if (!present.length) continue;
      jobs.push([i, present]);
    }
    if (!jobs.length) {
      if (!dirty.size) toast("Nothing changed");
      return;
    }
    save.disabled = true;
    let failed = 0;
    for (const [i, values] of jobs) {
      const run = runs[i];
      clear(rowStatus[i], h("span.muted", "saving…"));
      try {
        await api(`/studies/${encodeURIComponent(study.id)}/runs/${encodeURIComponent(run.number)}/observations`, {
          method: "PUT",
          body: { values },
        });
        dirty.delete(i);
        cells[i].forEach((c) => c.removeAttribute("aria-invalid"));
        clear(rowStatus[i], h("span.ok-text", "saved"));
      } catch (err) {
        failed++;
        clear(rowStatus[i], h("span.field-error", { role: "alert" }, err.message));
      }
    }
    save.disabled = false;
    if (failed) errors.append(errorBox(new Error(`${failed} run(s) were not saved; see the rows marked in red`), "Save"));
    else toast(`Saved ${jobs.length} run(s)`);
    reload();
  }

  const wrap = h(
    "section.card.measured",
    h("h2", "Measured data"),
    h(
      "p.hint",
      `Type the observations (${study.response?.output || "response"}) per run and replicate, or paste a block copied from a spreadsheet ` +
        "(tab, comma or newline separated) into the first cell. Saved values are marked measured.",
    ),
    h(
      "div.table-wrap",
      h(
        "table.obs-grid",
        h(
          "thead",
          h(
            "tr",
            h("th", { scope: "col" }, "Run"),
            factors.map((f) => h("th.num", { scope: "col" }, `${f.name}${f.unit ? ` (${f.unit})` : ""}`)),
            Array.from({ length: reps }, (_, k) => h("th.num", { scope: "col" }, `y${k + 1}`)),
            h("th", { scope: "col" }, ""),
          ),
        ),
        h("tbody", body),
      ),
    ),
    errors,
    h("div.actions", save),
  );
  return wrap;
}
