// Small DOM and formatting helpers shared by the views.

// h("div.card", {onclick}, child, ...) — tag with optional .classes and #id.
export function h(spec, attrs = null, ...children) {
  const m = /^([a-z0-9-]+)?((?:[.#][\w-]+)*)$/i.exec(spec);
  const el = document.createElement((m && m[1]) || "div");
  const rest = m ? m[2] : "";
  for (const part of rest.match(/[.#][\w-]+/g) || []) {
    if (part[0] === ".") el.classList.add(part.slice(1));
    else el.id = part.slice(1);
  }
  if (attrs && (typeof attrs !== "object" || attrs instanceof Node || Array.isArray(attrs))) {
    children.unshift(attrs);
    attrs = null;
  }
  for (const [k, v] of Object.entries(attrs || {})) {
    if (v === undefined || v === null || v === false) continue;
    if (k.startsWith("on") && typeof v === "function") el.addEventListener(k.slice(2), v);
    else if (k === "class") el.className += ` ${v}`;
    else if (k === "dataset") Object.assign(el.dataset, v);
    else if (k === "style" && typeof v === "object") Object.assign(el.style, v);
    else if (k in el && typeof v !== "string") el[k] = v;
    else el.setAttribute(k, v === true ? "" : v);
  }
  append(el, children);
  return el;
}

function append(el, children) {
  for (const c of children.flat(Infinity)) {
    if (c === null || c === undefined || c === false) continue;
    el.append(c instanceof Node ? c : document.createTextNode(String(c)));
  }
}

export function clear(el, ...children) {
  el.replaceChildren();
  append(el, children);
  return el;
}

const nf = new Map();
export function num(value, digits = 2) {
  if (value === null || value === undefined || value === "" || typeof value === "boolean") return "—";
  const x = Number(value);
  if (!Number.isFinite(x)) return "—";
  if (!nf.has(digits)) {
    nf.set(
      digits,
      new Intl.NumberFormat("en-US", {
        minimumFractionDigits: digits,
        maximumFractionDigits: digits,
        useGrouping: false,
      }),
    );
  }
  return nf.get(digits).format(x).replace("-", "−");
}

// Up to `sig` significant digits, no trailing zeros (level values, raw observations).
export function sig(value, s = 4) {
  if (value === null || value === undefined || value === "") return "—";
  if (typeof value === "string") return value;
  const x = Number(value);
  if (!Number.isFinite(x)) return "—";
  if (x === 0) return "0";
  if (Math.abs(x) < 1e-4) return x.toExponential(Math.max(0, s - 2)).replace(/-/g, "−");
  const digits = Math.max(0, Math.min(8, s - 1 - Math.floor(Math.log10(Math.abs(x)))));
  return String(Number(x.toFixed(digits))).replace("-", "−");
}

// Numbers in scientific notation where fixed would hide them (time steps).
export function sci(value, s = 3) {
  if (value === null || value === undefined) return "—";
  const x = Number(value);
  if (!Number.isFinite(x)) return "—";
  const a = Math.abs(x);
  if (a !== 0 && (a < 1e-3 || a >= 1e6)) return x.toExponential(s - 1).replace("-", "−");
  return sig(x, s + 1);
}

export function duration(seconds) {
  if (seconds === null || seconds === undefined || !Number.isFinite(Number(seconds))) return "—";
  let s = Math.max(0, Math.round(Number(seconds)));
  if (s < 60) return `${s} s`;
  const m = Math.floor(s / 60);
  s %= 60;
  if (m < 60) return `${m} min ${String(s).padStart(2, "0")} s`;
  return `${Math.floor(m / 60)} h ${String(m % 60).padStart(2, "0")} min`;
}

export function date(iso) {
  if (!iso) return "—";
  const d = new Date(iso);
  if (Number.isNaN(d.getTime())) return String(iso);
  const pad = (n) => String(n).padStart(2, "0");
  return (
    `${d.getFullYear()}-${pad(d.getMonth() + 1)}-${pad(d.getDate())} ` +
    `${pad(d.getHours())}:${pad(d.getMinutes())}`
  );
}

// Progress arrives as a fraction 0..1 or as percent 0..100; a finished run is 100 %.
export function percent(progress, status) {
  if (status === "done") return 100;
  if (progress === null || progress === undefined) return 0;
  const x = Number(progress);
  if (!Number.isFinite(x)) return 0;
  return Math.max(0, Math.min(100, x <= 1 ? x * 100 : x));
}

export function progressBar(progress, status) {
  const pct = percent(progress, status);
  return h(
    "div.progress",
    {
      role: "progressbar",
      "aria-valuemin": "0",
      "aria-valuemax": "100",
      "aria-valuenow": String(Math.round(pct)),
      title: `${num(pct, 0)} %`,
      class: `st-${status || "pending"}`,
    },
    h("span.bar", { style: { width: `${pct}%` } }),
    h("span.label", `${num(pct, 0)} %`),
  );
}

export function badge(status) {
  return h(`span.badge`, { class: `st-${status || "unknown"}` }, status || "—");
}

export const ACTIVE = new Set(["queued", "running", "pending_launch", "launching"]);

// A visible, dismissable failure message (every fetch that fails ends in one of these).
export function errorBox(err, context = "") {
  const text = err && err.detail !== undefined ? detailText(err.detail) : String(err?.message || err);
  const status = err && err.status ? ` (HTTP ${err.status})` : "";
  return h(
    "div.alert.error",
    { role: "alert" },
    h("strong", context ? `${context}: ` : "Error: "),
    text,
    status,
  );
}

export function detailText(detail) {
  if (typeof detail === "string") return detail;
  if (Array.isArray(detail)) return detail.map((e) => e.msg || JSON.stringify(e)).join("; ");
  return JSON.stringify(detail);
}

export function notice(text, kind = "info") {
  return h("div.alert", { class: kind, role: "status" }, text);
}

let toastTimer = null;
export function toast(text, kind = "info") {
  let el = document.getElementById("toast");
  if (!el) {
    el = h("div#toast", { role: "status", "aria-live": "polite" });
    document.body.append(el);
  }
  el.className = `show ${kind}`;
  el.textContent = text;
  clearTimeout(toastTimer);
  toastTimer = setTimeout(() => {
    el.className = "";
  }, 4000);
}

// A table inside a horizontally scrolling wrapper (phones).
export function table(head, rows, opts = {}) {
  const thead = h(
    "thead",
    h(
      "tr",
      head.map((c) =>
        typeof c === "string" ? h("th", { scope: "col" }, c) : h("th", { scope: "col", ...c.attrs }, c.label),
      ),
    ),
  );
  const tbody = h("tbody", rows);
  // Right-align the heading of a column whose cells are numbers.
  const first = tbody.rows[0];
  const heads = [...thead.rows[0].cells];
  if (first) {
    heads.forEach((th, i) => {
      if (first.cells[i]?.classList.contains("num")) th.classList.add("num");
    });
  }
  // opts.stack: on a phone each row becomes a card whose cells carry their column's name
  if (opts.stack) {
    for (const row of tbody.rows) {
      [...row.cells].forEach((cell, i) => {
        if (i > 0 && heads[i] && !cell.dataset.label) cell.dataset.label = heads[i].textContent;
      });
    }
  }
  const t = h("table", { class: `${opts.class || ""}${opts.stack ? " stack" : ""}` }, opts.caption ? h("caption", opts.caption) : null, thead, tbody);
  if (opts.foot) t.append(h("tfoot", opts.foot));
  return h("div.table-wrap", t);
}

export function section(title, ...children) {
  return h("section.card", h("h2", title), ...children);
}

// Parse a comma list of levels: numbers where every entry is a number, names otherwise.
export function parseList(text) {
  const parts = String(text)
    .split(/[,;]/)
    .map((s) => s.trim())
    .filter((s) => s !== "");
  const nums = parts.map((s) => Number(s));
  return nums.every((x) => Number.isFinite(x)) ? nums : parts;
}

export function unitOf(unit) {
  return unit ? ` ${unit}` : "";
}

export function debounce(fn, ms) {
  let t = null;
  return (...args) => {
    clearTimeout(t);
    t = setTimeout(() => fn(...args), ms);
  };
}
