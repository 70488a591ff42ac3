// New study: base scene (or measured mode), factors and levels, interactions, the array the
// server picks (POST /designs/preview, with its reason), the run table, response, create.

import { api } from "../api.js";
import { clearFieldErrors, showFieldErrors } from "../forms.js";
import { clear, debounce, errorBox, h, sig, toast } from "../ui.js";
import { designPreview } from "./design-preview.js";
import {
  buildBody,
  CHARACTERISTICS,
  dropDraft,
  EXTRA_SCENE_FIELDS,
  getPath,
  loadDraft,
  localProblems,
  newState,
  nextFactorName,
  OUTPUTS,
  saveDraft,
  setPath,
  suggestLevels,
  TEMPLATE_KEY,
} from "./study-form.js";

function readParameters(body) {
  if (Array.isArray(body)) return { params: body, scene: {} };
  const params = body.parameters || body.scene_parameters || body.items || [];
  const scene = body.default_scene || body.scene || body.defaults || {};
  return { params, scene };
}

function listOf(body, key) {
  if (Array.isArray(body)) return body;
  return body?.[key] || body?.items || [];
}

export async function renderNewStudy(root) {
  clear(root, h("p.muted", "Loading the scene parameters…"));
  let params;
  let defaultScene;
  let cards;
  let arrays;
  try {
    const [p, m, a] = await Promise.all([api("/parameters"), api("/materials"), api("/arrays")]);
    ({ params, scene: defaultScene } = readParameters(p));
    cards = listOf(m, "materials").map((c) => (typeof c === "string" ? { name: c } : c));
    arrays = listOf(a, "arrays");
  } catch (err) {
    clear(root, errorBox(err, "Could not load the scene parameters, materials or arrays"));
    return;
  }
  const byName = Object.fromEntries(params.map((p) => [p.parameter, p]));
  const sceneFields = [...params.filter((p) => p.kind !== "card"), ...EXTRA_SCENE_FIELDS.filter((f) => !byName[f.parameter])];
  const baseScene = structuredClone(defaultScene || {});
  for (const f of sceneFields) if (getPath(baseScene, f.parameter) === undefined && f.default !== undefined) setPath(baseScene, f.parameter, f.default);
  if (getPath(baseScene, "material") === undefined) setPath(baseScene, "material", byName.material?.default || cards[0]?.name);

  const state = loadDraft() || newState(baseScene);
  state.scene = { ...structuredClone(baseScene), ...(state.scene || {}) };
  let preview = null;
  let alive = true;
  let previewSeq = 0;

  const form = h("form.study-form", { novalidate: true, autocomplete: "off" });
  const previewBox = h("div.preview", { "aria-live": "polite" });
  const errorsBox = h("div.form-errors");

  const changed = (structural = false) => {
    saveDraft(state);
    if (structural) paint();
    schedulePreview();
  };

  const input = (field, value, onInput, attrs = {}) =>
    h("input", {
      value: value ?? "",
      dataset: { field },
      oninput: (ev) => {
        onInput(ev.target.value);
        changed();
      },
      ...attrs,
    });

  const select = (field, options, value, onChange, attrs = {}) =>
    h(
      "select",
      {
        dataset: { field },
        onchange: (ev) => {
          onChange(ev.target.value);
        },
        ...attrs,
      },
      options.map((o) => h("option", { value: o.value, selected: String(o.value) === String(value ?? "") }, o.label)),
    );

  function sceneSection() {
    const material = select(
      "scene.material",
      cards.map((c) => ({ value: c.name, label: c.name })),
      state.scene.material,
      (v) => {
        state.scene.material = v;
        changed();
      },
      { id: "scene-material" },
    );
    const fields = sceneFields.map((p) => {
      const value = getPath(state.scene, p.parameter);
      const range =
        p.limit_min !== undefined && p.limit_min !== null ? `accepted ${sig(p.limit_min)}–${sig(p.limit_max)}${p.unit ? ` ${p.unit}` : ""}` : "";
      return h(
        "label.field",
        h("span.lbl", p.label, p.unit ? h("span.unit", ` (${p.unit})`) : null),
        input(
          `scene.${p.parameter}`,
          value,
          (v) => setPath(state.scene, p.parameter, v === "" ? undefined : Number(v)),
          { type: "number", step: "any", name: p.parameter, inputmode: "decimal" },
        ),
        range ? h("span.hint", range) : null,
      );
    });
    const tier = select(
      "tier",
      [
        { value: "", label: "as set (particles per chip)" },
        { value: "draft", label: "draft (6 particles per chip)" },
        { value: "standard", label: "standard (10)" },
        { value: "fine", label: "fine (20)" },
      ],
      state.tier,
      (v) => {
        state.tier = v;
        changed();
      },
      { id: "tier" },
    );
    return h(
      "fieldset.card",
      h("legend", "Base scene"),
      h("p.hint", "Every run starts from this scene; each factor then sets one of its fields."),
      h("div.grid", h("label.field", h("span.lbl", "Material card"), material), ...fields, h("label.field", h("span.lbl", "Resolution tier"), tier)),
    );
  }

  function factorRow(f, i) {
    const simulated = state.mode === "simulated";
    const param = byName[f.parameter];
    const range =
      simulated && param && param.kind !== "card"
        ? `suggested ${sig(param.min)}–${sig(param.max)}${param.unit ? ` ${param.unit}` : ""}` +
          (param.limit_min !== undefined ? `; accepted ${sig(param.limit_min)}–${sig(param.limit_max)}` : "")
        : simulated && param?.kind === "card"
          ? `cards: ${(param.choices || cards.map((c) => c.name)).join(", ")}`
          : "comma separated; numbers or names";
    const paramSelect = simulated
      ? select(
          `factors[${i}].parameter`,
          [{ value: "", label: "— scene parameter —" }, ...params.map((p) => ({ value: p.parameter, label: `${p.label}${p.unit ? ` (${p.unit})` : ""}` }))],
          f.parameter,
          (v) => {
            f.parameter = v;
            const count = String(f.levels).split(",").filter((s) => s.trim()).length || 3;
            f.levels = suggestLevels(byName[v], Math.max(2, count));
            changed(true);
          },
          { "aria-label": `Factor ${f.name} parameter`, class: "param" },
        )
      : null;
    return h(
      "div.factor-row.row",
      { dataset: { factor: f.name, index: String(i), parameter: simulated ? f.parameter || "" : "" } },
      h("label.field.narrow", h("span.lbl", "Name"), input(`factors[${i}].name`, f.name, (v) => (f.name = v), { "aria-label": "Factor name", class: "fname", maxlength: "40" })),
      simulated
        ? h("label.field", h("span.lbl", "Scene parameter"), paramSelect)
        : h("label.field.narrow", h("span.lbl", "Unit"), input(`factors[${i}].unit`, f.unit, (v) => (f.unit = v), { "aria-label": "Factor unit", class: "funit" })),
      h(
        "label.field.wide",
        h("span.lbl", "Levels", simulated && param?.unit ? h("span.unit", ` (${param.unit})`) : null),
        input(`factors[${i}].levels`, f.levels, (v) => (f.levels = v), { "aria-label": `Factor ${f.name} levels`, class: "flevels", placeholder: "e.g. 1, 2, 3" }),
        h("span.hint", range),
      ),
      h(
        "button.icon.secondary",
        {
          type: "button",
          title: `Remove factor ${f.name}`,
          "aria-label": `Remove factor ${f.name}`,
          onclick: () => {
            state.factors.splice(i, 1);
            state.interactions = state.interactions.filter((p) => p.includes(f.name) === false);
            changed(true);
          },
        },
        "✕",
      ),
    );
  }

  function addFactor() {
    const name = nextFactorName(state.factors);
    const count = state.factors.length ? String(state.factors.at(-1).levels).split(",").filter((s) => s.trim()).length || 3 : 3;
    if (state.mode === "simulated") {
      const used = new Set(state.factors.map((f) => f.parameter));
      const param = params.find((p) => !used.has(p.parameter) && p.kind !== "card") || params[0];
      state.factors.push({ name, parameter: param?.parameter || "", unit: "", levels: suggestLevels(param, count) });
    } else {
      state.factors.push({ name, parameter: "", unit: "", levels: Array.from({ length: count }, (_, k) => k + 1).join(", ") });
    }
    changed(true);
  }

  function interactionsSection() {
    const names = state.factors.map((f) => f.name.trim()).filter(Boolean);
    const a = h("select", { "aria-label": "Interaction first factor", id: "ix-a" }, names.map((n) => h("option", { value: n }, n)));
    const b = h("select", { "aria-label": "Interaction second factor", id: "ix-b" }, names.map((n, k) => h("option", { value: n, selected: k === 1 }, n)));
    const add = h(
      "button.secondary",
      {
        type: "button",
        disabled: names.length < 2,
        onclick: () => {
          if (a.value === b.value) return toast("An interaction needs two different factors", "error");
          if (state.interactions.some(([x, y]) => (x === a.value && y === b.value) || (x === b.value && y === a.value))) return;
          state.interactions.push([a.value, b.value]);
          changed(true);
        },
      },
      "Add interaction",
    );
    return h(
      "div.interactions",
      { dataset: { field: "interactions" } },
      h("h3", "Interactions ", h("span.hint", "(optional; each takes columns and degrees of freedom)")),
      h(
        "ul.chips",
        state.interactions.map(([x, y], k) =>
          h(
            "li.chip",
            { dataset: { field: `interactions[${k}]` } },
            `${x}×${y}`,
            h("button.icon", { type: "button", "aria-label": `Remove interaction ${x}×${y}`, onclick: () => { state.interactions.splice(k, 1); changed(true); } }, "✕"),
          ),
        ),
      ),
      names.length >= 2 ? h("div.row.inline", a, h("span", "×"), b, add) : h("p.hint", "Add two factors to ask for their interaction."),
    );
  }

  function responseSection() {
    const custom = !OUTPUTS.some((o) => o.value === state.response.output);
    const outputSel = select(
      "response.output",
      [...OUTPUTS.map((o) => ({ value: o.value, label: `${o.label} (${o.unit}) — ${o.value}` })), ...(state.mode === "measured" ? [{ value: "__other", label: "other measured quantity…" }] : [])],
      custom ? "__other" : state.response.output,
      (v) => {
        state.response.output = v === "__other" ? "" : v;
        changed(true);
      },
      { id: "response-output" },
    );
    const charSel = select(
      "response.characteristic",
      CHARACTERISTICS.map((c) => ({ value: c.value, label: `${c.label}: ${c.formula}` })),
      state.response.characteristic,
      (v) => {
        state.response.characteristic = v;
        changed();
      },
      { id: "response-characteristic" },
    );
    return h(
      "fieldset.card",
      h("legend", "Response"),
      h(
        "div.grid",
        h("label.field.wide", h("span.lbl", "Output"), outputSel),
        custom && state.mode === "measured"
          ? h("label.field", h("span.lbl", "Quantity name"), input("response.output", state.response.output, (v) => (state.response.output = v), { placeholder: "e.g. pull_off_force_n" }))
          : null,
        h("label.field.wide", h("span.lbl", "Quality characteristic (S/N, dB)"), charSel),
        h(
          "label.field.narrow",
          h("span.lbl", "Replicates"),
          input("replicates", state.replicates, (v) => (state.replicates = v === "" ? "" : Number(v)), { type: "number", min: "1", max: "50", step: "1", id: "replicates" }),
          state.mode === "simulated"
            ? h("span.hint", "each simulated replicate starts from its own jittered lattice (≤ 0.001 dx), so their spread is the cut's run-to-run scatter")
            : null,
        ),
      ),
    );
  }

  function paint() {
    const simulated = state.mode === "simulated";
    const modeRadio = (value, label) =>
      h(
        "label.radio",
        h("input", {
          type: "radio",
          name: "mode",
          value,
          checked: state.mode === value,
          onchange: () => {
            state.mode = value;
            state.factors = [];
            state.interactions = [];
            if (value === "simulated" && !OUTPUTS.some((o) => o.value === state.response.output)) state.response.output = "surface.ra_um";
            changed(true);
          },
        }),
        label,
      );
    const arraySel = select(
      "array",
      [{ value: "", label: "automatic (smallest that fits)" }, ...arrays.map((a) => ({ value: a.name, label: `${a.name} — ${a.runs} runs, levels ${[...new Set(a.levels)].join("/")}` }))],
      state.array,
      (v) => {
        state.array = v;
        changed();
      },
      { id: "array" },
    );
    clear(
      form,
      h(
        "fieldset.card",
        h("legend", "Study"),
        h(
          "div.grid",
          h("label.field.wide", h("span.lbl", "Name"), input("name", state.name, (v) => (state.name = v), { id: "study-name", required: true, maxlength: "200", placeholder: "e.g. Ti-6Al-4V roughness, rake × feed" })),
          h("div.field", h("span.lbl", "Mode"), h("div.row.inline", { role: "radiogroup", "aria-label": "Mode" }, modeRadio("simulated", "simulated (SPH runs)"), modeRadio("measured", "measured (real cuts)"))),
        ),
      ),
      simulated ? sceneSection() : null,
      h(
        "fieldset.card",
        h("legend", "Factors and levels"),
        h("p.hint", simulated ? "Each factor sets one scene parameter; levels are a comma list in the parameter's unit." : "Name each factor and its unit; levels are a comma list."),
        h("div.factors", { dataset: { field: "factors" } }, state.factors.map(factorRow)),
        h("button.secondary", { type: "button", id: "add-factor", onclick: addFactor }, "+ Add factor"),
        interactionsSection(),
        h("label.field", h("span.lbl", "Orthogonal array"), arraySel),
      ),
      h("section.card", h("h2", "Design preview"), previewBox),
      responseSection(),
      errorsBox,
      h(
        "div.actions.form-actions",
        h("button.secondary", { type: "button", id: "reset-form", onclick: () => { dropDraft(); Object.assign(state, newState(baseScene)); changed(true); } }, "Reset"),
        h("button.secondary", { type: "button", id: "as-template", onclick: asTemplate }, "Use as schedule template"),
        h("button.secondary", { type: "submit", id: "create", value: "create" }, "Create study"),
        simulated ? h("button.primary", { type: "submit", id: "create-launch", value: "launch" }, "Create and launch") : null,
      ),
    );
  }

  function paintPreview() {
    if (!state.factors.length) {
      clear(previewBox, h("p.muted", "Add factors to see the array the server chooses and its run table."));
      return;
    }
    if (!preview) return;
    const units = Object.fromEntries(state.factors.map((f) => [f.name, state.mode === "simulated" ? byName[f.parameter]?.unit : f.unit]));
    clear(previewBox, designPreview(preview, state.factors, units));
  }

  const runPreview = async () => {
    if (!alive) return;
    clearFieldErrors(form);
    paintPreview();
    if (!state.factors.length) return;
    const problems = localProblems(state, byName);
    if (problems.length) {
      showFieldErrors(form, { fieldErrors: () => problems });
      preview = null;
      clear(previewBox, h("p.muted", "Complete the factors above to see the design."));
      return;
    }
    const seq = ++previewSeq;
    previewBox.classList.add("loading");
    try {
      const p = await api("/designs/preview", { method: "POST", body: buildBody(state, byName) });
      if (seq !== previewSeq || !alive) return;
      preview = p;
      paintPreview();
    } catch (err) {
      if (seq !== previewSeq || !alive) return;
      preview = null;
      showFieldErrors(form, err, { body: "factors" });
      clear(previewBox, errorBox(err, "This design does not fit"));
    } finally {
      previewBox.classList.remove("loading");
    }
  };
  const schedulePreview = debounce(runPreview, 350);

  function asTemplate() {
    try {
      localStorage.setItem(TEMPLATE_KEY, JSON.stringify(buildBody(state, byName), null, 2));
    } catch {
      /* fall through: the schedules page starts empty */
    }
    location.hash = "#/schedules";
  }

  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    const launch = ev.submitter?.value === "launch";
    const problems = localProblems(state, byName);
    if (!state.name.trim()) problems.unshift({ field: "name", reason: "give the study a name" });
    if (!state.factors.length) problems.unshift({ field: "factors", reason: "add at least one factor" });
    if (problems.length) {
      showFieldErrors(form, { fieldErrors: () => problems });
      form.querySelector("[aria-invalid]")?.focus();
      return;
    }
    const buttons = form.querySelectorAll("button[type=submit]");
    buttons.forEach((b) => (b.disabled = true));
    let study;
    try {
      study = await api("/studies", { method: "POST", body: buildBody(state, byName) });
    } catch (err) {
      showFieldErrors(form, err, { body: "factors" });
      buttons.forEach((b) => (b.disabled = false));
      form.querySelector("[aria-invalid]")?.focus();
      return;
    }
    if (launch) {
      try {
        await api(`/studies/${encodeURIComponent(study.id)}/launch`, { method: "POST" });
        toast(`Study ${study.name} created and launched`);
      } catch (err) {
        toast(`Created, but the launch failed: ${err.message}`, "error");
      }
    } else {
      toast(`Study ${study.name} created`);
    }
    dropDraft();
    location.hash = `#/studies/${encodeURIComponent(study.id)}`;
  });

  paint();
  clear(root, h("div.page-head", h("h1", "New study"), h("p.muted", "Taguchi orthogonal-array study: simulated SPH cuts or measured real cuts.")), form);
  schedulePreview();
  return () => {
    alive = false;
  };
}
