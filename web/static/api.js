// The one door to the HTTP API (architecture.md, "Public HTTP contract").
// Every call goes through `api()`: it adds the bearer token when one is kept, asks for one
// once when the server answers 401, and turns every failure into an ApiError whose `detail`
// is the server's text, so views can show it next to the field it names.

export const BASE = "/api/v1";
const TOKEN_KEY = "kerf.token";

export class ApiError extends Error {
  constructor(status, detail, path, errors = null) {
    super(typeof detail === "string" ? detail : JSON.stringify(detail));
    this.status = status;
    this.detail = detail;
    this.path = path;
    this.errors = errors; // FastAPI's list of {loc, msg} when the server sent one
  }

  // [{field, reason}] read from "field: reason; field: reason" or from `errors`.
  fieldErrors() {
    if (Array.isArray(this.errors) && this.errors.length) {
      return this.errors.map((e) => ({
        field: locToPath(e.loc || []),
        reason: e.msg || String(e.type || "invalid"),
      }));
    }
    if (Array.isArray(this.detail)) {
      return this.detail.map((e) => ({ field: locToPath(e.loc || []), reason: e.msg || "" }));
    }
    const text = typeof this.detail === "string" ? this.detail : this.message;
    return text
      .split(/;\s+/)
      .map((part) => {
        const m = /^([^\s:]+(?:\[\d+\])?(?:\.[^\s:]+)*):\s+(.*)$/s.exec(part);
        return m ? { field: m[1], reason: m[2] } : { field: "", reason: part };
      });
  }
}

function locToPath(loc) {
  const parts = [...loc];
  if (["body", "query", "path"].includes(parts[0])) parts.shift();
  let out = "";
  for (const p of parts) {
    if (typeof p === "number") out += `[${p}]`;
    else out += out ? `.${p}` : String(p);
  }
  return out;
}

export function getToken() {
  try {
    return localStorage.getItem(TOKEN_KEY) || "";
  } catch {
    return "";
  }
}

function setToken(token) {
  try {
    if (token) localStorage.setItem(TOKEN_KEY, token);
    else localStorage.removeItem(TOKEN_KEY);
  } catch {
    /* private mode: the token lives for this page only */
  }
}

let pendingAsk = null;

// One dialog for all the requests that met a 401 at the same time.
function askToken(reason) {
  if (pendingAsk) return pendingAsk;
  const dialog = document.getElementById("token-dialog");
  const input = document.getElementById("token-input");
  const form = document.getElementById("token-form");
  const cancel = document.getElementById("token-cancel");
  document.getElementById("token-reason").textContent =
    `${reason || "This server asks for a bearer token."} Create one with "kerf token create NAME" ` +
    "and paste it here; it is kept in this browser.";
  pendingAsk = new Promise((resolve) => {
    const done = (token) => {
      form.removeEventListener("submit", onSubmit);
      cancel.removeEventListener("click", onCancel);
      if (dialog.open) dialog.close();
      pendingAsk = null;
      resolve(token);
    };
    const onSubmit = (ev) => {
      ev.preventDefault();
      const token = input.value.trim();
      if (token) {
        setToken(token);
        input.value = "";
        done(token);
      }
    };
    const onCancel = () => done("");
    form.addEventListener("submit", onSubmit);
    cancel.addEventListener("click", onCancel);
    dialog.showModal();
    input.focus();
  });
  return pendingAsk;
}

function url(path, query) {
  let u = path.startsWith("/api/") || path.startsWith("/health") ? path : BASE + path;
  if (query) {
    const qs = new URLSearchParams();
    for (const [k, v] of Object.entries(query)) {
      if (v !== undefined && v !== null && v !== "") qs.set(k, String(v));
    }
    const s = qs.toString();
    if (s) u += (u.includes("?") ? "&" : "?") + s;
  }
  return u;
}

async function readDetail(res) {
  const type = res.headers.get("content-type") || "";
  try {
    if (type.includes("json")) {
      const body = await res.json();
      return { detail: body.detail ?? body, errors: body.errors ?? null };
    }
    const text = await res.text();
    return { detail: text || res.statusText, errors: null };
  } catch {
    return { detail: res.statusText || `HTTP ${res.status}`, errors: null };
  }
}

/**
 * fetch a route of the API.
 * @param {string} path  "/studies" (prefixed with /api/v1) or a full "/api/v1/..." path
 * @param {{method?: string, body?: any, query?: object, as?: "json"|"text"|"blob"|"response"}} opts
 */
export async function api(path, opts = {}) {
  const { method = "GET", body, query, as = "json" } = opts;
  const target = url(path, query);
  for (let attempt = 0; attempt < 2; attempt++) {
    const headers = { Accept: as === "json" ? "application/json" : "*/*" };
    const token = getToken();
    if (token) headers.Authorization = `Bearer ${token}`;
    if (body !== undefined) headers["Content-Type"] = "application/json";
    let res;
    try {
      res = await fetch(target, {
        method,
        headers,
        body: body === undefined ? undefined : JSON.stringify(body),
      });
    } catch (err) {
      throw new ApiError(0, `the server did not answer (${err.message})`, target);
    }
    if (res.status === 401 && attempt === 0) {
      const { detail } = await readDetail(res);
      if (token) setToken(""); // the kept one was refused: ask again
      const fresh = await askToken(typeof detail === "string" ? detail : "");
      if (fresh) continue;
      throw new ApiError(401, detail || "a bearer token is required", target);
    }
    if (!res.ok) {
      const { detail, errors } = await readDetail(res);
      throw new ApiError(res.status, detail, target, errors);
    }
    if (as === "response") return res;
    if (as === "blob") return res.blob();
    if (as === "text") return res.text();
    if (res.status === 204) return null;
    const text = await res.text();
    return text ? JSON.parse(text) : null;
  }
  throw new ApiError(401, "a bearer token is required", target);
}

// Download a file through the API (so a bearer token travels with it).
export async function download(path, filename) {
  const blob = await api(path, { as: "blob" });
  const href = URL.createObjectURL(blob);
  const a = document.createElement("a");
  a.href = href;
  a.download = filename;
  document.body.append(a);
  a.click();
  a.remove();
  setTimeout(() => URL.revokeObjectURL(href), 10000);
}

export function hasToken() {
  return Boolean(getToken());
}
