// The new-study form's data: its state, the study body it makes, and local checks that keep
// obviously unfinished input from reaching the server.

import { parseList } from "../ui.js";

export const OUTPUTS = [
  { value: "surface.ra_um", label: "Surface roughness Ra", unit: "µm" },
  { value: "forces.fc_n_per_mm", label: "Cutting force F_c", unit: "N/mm" },
  { value: "forces.ft_n_per_mm", label: "Thrust force F_t", unit: "N/mm" },
  { value: "chip.thickness_mm", label: "Chip thickness", unit: "mm" },
];

export const CHARACTERISTICS = [
  { value: "smaller_is_better", label: "smaller is better", formula: "−10 log10(Σy²/n)" },
  { value: "larger_is_better", label: "larger is better", formula: "−10 log10(Σ(1/y²)/n)" },
  { value: "nominal_is_best", label: "nominal is best", formula: "10 log10(ȳ²/s²)" },
  { value: "nominal_is_best_adjusted", label: "nominal is best (adjusted)", formula: "10 log10(ȳ²/s² − 1/n)" },
  { value: "nominal_is_best_variance", label: "nominal is best (variance only)", formula: "−10 log10(s²)" },
];

// Base-scene fields shown on the form besides the factor parameters of /parameters.
export const EXTRA_SCENE_FIELDS = [
  { parameter: "cut.length_mm", label: "Length of cut", unit: "mm", default: 0.5, limit_min: 0.05, limit_max: 20, kind: "number" },
];

const DRAFT_KEY = "kerf.draft";
export const TEMPLATE_KEY = "kerf.template";

export function getPath(obj, path) {
  return path.split(".").reduce((o, k) => (o && typeof o === "object" ? o[k] : undefined), obj);
}

export function setPath(obj, path, value) {
  const keys = path.split(".");
  let o = obj;
  for (const k of keys.slice(0, -1)) {
    if (!o[k] || typeof o[k] !== "object") o[k] = {};
    o = o[k];
  }
  o[keys[keys.length - 1]] = value;
}

export function newState(defaultScene) {
  return {
    name: "",
    mode: "simulated",
    tier: "",
    scene: structuredClone(defaultScene || {}),
    factors: [],
    interactions: [],
    array: "",
    response: { output: "surface.ra_um", characteristic: "smaller_is_better" },
    replicates: 1,
  };
}

export function loadDraft() {
  try {
    const s = JSON.parse(localStorage.getItem(DRAFT_KEY) || "null");
    return s && Array.isArray(s.factors) ? s : null;
  } catch {
    return null;
  }
}

export function saveDraft(state) {
  try {
    localStorage.setItem(DRAFT_KEY, JSON.stringify(state));
  } catch {
    /* storage full or disabled: the form still works */
  }
}

export function dropDraft() {
  try {
    localStorage.removeItem(DRAFT_KEY);
  } catch {
    /* nothing kept */
  }
}

export function nextFactorName(factors) {
  const used = new Set(factors.map((f) => f.name));
  for (const c of "ABCDEFGHJKLMNOPQRSTUVWXYZ") if (!used.has(c)) return c;
  return `F${factors.length + 1}`;
}

// Levels suggested for a newly added parameter factor: spread over the picker's range.
export function suggestLevels(param, count) {
  if (!param) return "";
  if (param.kind === "card") return (param.choices || []).slice(0, count).join(", ");
  const lo = Number(param.min);
  const hi = Number(param.max);
  if (!Number.isFinite(lo) || !Number.isFinite(hi)) return "";
  const out = [];
  for (let i = 0; i < count; i++) {
    let v = lo + ((hi - lo) * i) / (count - 1);
    v = param.kind === "int" ? Math.round(v) : Number(v.toPrecision(3));
    out.push(v);
  }
  return out.join(", ");
}

export function factorLevels(f, param) {
  if (param && param.kind === "card") {
    return String(f.levels)
      .split(",")
      .map((s) => s.trim())
      .filter(Boolean);
  }
  return parseList(f.levels);
}

// The study body of architecture.md ("POST /studies").
export function buildBody(state, paramsByName) {
  const simulated = state.mode === "simulated";
  const body = {
    name: state.name.trim() || "untitled study",
    mode: state.mode,
    factors: state.factors.map((f) => {
      const param = simulated ? paramsByName[f.parameter] : null;
      const out = { name: f.name.trim(), levels: factorLevels(f, param) };
      const unit = simulated ? param?.unit : f.unit;
      if (unit) out.unit = unit;
      if (simulated && f.parameter) out.parameter = f.parameter;
      return out;
    }),
    interactions: state.interactions.map((p) => [...p]),
    response: { ...state.response },
    replicates: Number(state.replicates) || 1,
  };
  if (state.array) body.array = state.array;
  if (simulated) {
    body.scene = structuredClone(state.scene);
    if (state.tier) body.tier = state.tier;
  }
  return body;
}

// Problems worth saying before the server is asked: [{field, reason}].
export function localProblems(state, paramsByName) {
  const out = [];
  const names = new Set();
  state.factors.forEach((f, i) => {
    const name = f.name.trim();
    if (!name) out.push({ field: `factors[${i}].name`, reason: "a factor needs a name" });
    else if (names.has(name)) out.push({ field: `factors[${i}].name`, reason: `the name ${name} is used twice` });
    names.add(name);
    if (state.mode === "simulated" && !f.parameter) {
      out.push({ field: `factors[${i}].parameter`, reason: "choose the scene parameter this factor sets" });
    }
    const levels = factorLevels(f, paramsByName[f.parameter]);
    if (levels.length < 2) out.push({ field: `factors[${i}].levels`, reason: "at least 2 levels, comma separated" });
    else if (new Set(levels.map(String)).size !== levels.length) {
      out.push({ field: `factors[${i}].levels`, reason: "levels must be distinct" });
    }
  });
  state.interactions.forEach(([a, b], i) => {
    if (!names.has(a) || !names.has(b)) out.push({ field: `interactions[${i}]`, reason: `${a}×${b} names a factor that is not in the study` });
  });
  const r = Number(state.replicates);
  if (!Number.isInteger(r) || r < 1 || r > 50) out.push({ field: "replicates", reason: "a whole number from 1 to 50" });
  return out;
}
