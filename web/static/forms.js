// Show the API's `detail` next to the field it names.
// Inputs carry data-field="factors[0].levels" (the server's own path notation); an error
// for "factors[0]" or "scene.tool.rake_deg" finds the closest element by prefix, and one that
// names a factor ("C: ...") finds that factor's row (data-factor="C").

import { h } from "./ui.js";

export function clearFieldErrors(root) {
  for (const el of root.querySelectorAll(".field-error")) el.remove();
  for (const el of root.querySelectorAll("[aria-invalid]")) el.removeAttribute("aria-invalid");
  const box = root.querySelector(".form-errors");
  if (box) box.replaceChildren();
}

function normalise(path) {
  return String(path || "")
    .replace(/^body\.?/, "")
    .replace(/\.(\d+)(?=\.|$)/g, "[$1]");
}

function findTarget(root, field, aliases = {}) {
  let path = normalise(field);
  if (aliases[path]) path = aliases[path];
  // A scene field that a factor sets: the error is about that factor's levels.
  const bare = path.replace(/^scene\./, "");
  const row = root.querySelector(`[data-parameter="${CSS.escape(bare)}"]`);
  if (row) return row.querySelector("[data-field$='.levels']") || row;
  const candidates = [path, `scene.${path}`];
  for (const candidate of candidates) {
    let p = candidate;
    while (p) {
      const el = root.querySelector(`[data-field="${CSS.escape(p)}"]`);
      if (el) return el;
      const cut = Math.max(p.lastIndexOf("."), p.lastIndexOf("["));
      if (cut <= 0) break;
      p = p.slice(0, cut);
    }
  }
  const byFactor = root.querySelector(`[data-factor="${CSS.escape(String(field))}"]`);
  if (byFactor) return byFactor.querySelector("[data-field$='.levels']") || byFactor;
  if (String(field).includes("×")) {
    const el = root.querySelector("[data-field='interactions']");
    if (el) return el;
  }
  return null;
}

/**
 * Place each "field: reason" of an ApiError next to its field; whatever names no field on
 * this form goes to the form's `.form-errors` box. Returns the number placed by field.
 */
export function showFieldErrors(root, err, aliases = {}) {
  clearFieldErrors(root);
  const box = root.querySelector(".form-errors");
  const items = typeof err.fieldErrors === "function" ? err.fieldErrors() : [{ field: "", reason: String(err.message || err) }];
  let placed = 0;
  for (const { field, reason } of items) {
    const target = field ? findTarget(root, field, aliases) : null;
    const text = field ? `${field}: ${reason}` : reason;
    if (target) {
      target.setAttribute("aria-invalid", "true");
      const holder = target.closest("label, .field, td, .row") || target.parentElement;
      holder.append(h("span.field-error", { role: "alert" }, text));
      placed++;
    } else if (box) {
      box.append(h("div.alert.error", { role: "alert" }, text + (err.status ? ` (HTTP ${err.status})` : "")));
    }
  }
  return placed;
}
