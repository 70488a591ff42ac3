// Schedules: a cron expression plus a study template (the new-study form's JSON); beat creates
// and launches the study when due. List, create, pause/resume (PATCH {"enabled"}).

import { api } from "../api.js";
import { clearFieldErrors, showFieldErrors } from "../forms.js";
import { badge, clear, date, errorBox, h, table, toast } from "../ui.js";
import { TEMPLATE_KEY } from "./study-form.js";

function templateText() {
  try {
    return localStorage.getItem(TEMPLATE_KEY) || "";
  } catch {
    return "";
  }
}

export function renderSchedules(root) {
  let alive = true;
  const list = h("div.schedules-out", h("p.muted", "Loading…"));

  const name = h("input#schedule-name", { dataset: { field: "name" }, placeholder: "e.g. nightly roughness check", maxlength: "200" });
  const cron = h("input#schedule-cron", { dataset: { field: "cron" }, placeholder: "0 2 * * *", required: true, value: "0 2 * * *" });
  const template = h("textarea#schedule-template", {
    dataset: { field: "template" },
    rows: "12",
    spellcheck: false,
    placeholder: 'the study body: {"name": ..., "factors": [...], "response": {...}, "mode": "simulated", "scene": {...}}',
  });
  template.value = templateText();
  const launch = h("input#schedule-launch", { type: "checkbox", checked: true });
  const errors = h("div.form-errors");
  const form = h(
    "form.card.schedule-form",
    { novalidate: true },
    h("h2", "New schedule"),
    h(
      "div.grid",
      h("label.field", h("span.lbl", "Name"), name),
      h("label.field", h("span.lbl", "Cron (minute hour day month weekday)"), cron, h("span.hint", "five fields, server time; e.g. 0 2 * * 1-5 = 02:00 on weekdays")),
      h("label.field.check-field", h("span.lbl", "Launch when created"), launch),
    ),
    h(
      "label.field",
      h("span.lbl", "Study template (JSON)"),
      template,
      h("span.hint", "Fill the ", h("a", { href: "#/new" }, "new-study form"), " and press “Use as schedule template”, or paste a study body."),
    ),
    errors,
    h("div.actions", h("button.primary", { type: "submit", id: "create-schedule" }, "Create schedule")),
  );

  form.addEventListener("submit", async (ev) => {
    ev.preventDefault();
    clearFieldErrors(form);
    let tpl;
    try {
      tpl = JSON.parse(template.value);
    } catch (err) {
      showFieldErrors(form, { fieldErrors: () => [{ field: "template", reason: `not valid JSON (${err.message})` }] });
      return;
    }
    const body = { cron: cron.value.trim(), template: tpl, launch: launch.checked };
    if (name.value.trim()) body.name = name.value.trim();
    try {
      await api("/schedules", { method: "POST", body });
      toast("Schedule created");
      load();
    } catch (err) {
      showFieldErrors(form, err);
    }
  });

  async function toggle(s, button) {
    button.disabled = true;
    try {
      await api(`/schedules/${encodeURIComponent(s.id)}`, { method: "PATCH", body: { enabled: !s.enabled } });
      toast(s.enabled ? "Schedule paused" : "Schedule resumed");
    } catch (err) {
      list.prepend(errorBox(err, "Could not change the schedule"));
    }
    load();
  }

  async function load() {
    let body;
    try {
      body = await api("/schedules");
    } catch (err) {
      if (alive) clear(list, errorBox(err, "Could not load the schedules"));
      return;
    }
    if (!alive) return;
    const items = Array.isArray(body) ? body : body.items || [];
    if (!items.length) {
      clear(list, h("div.empty", "No schedules yet."));
      return;
    }
    clear(
      list,
      table(
        ["Name", "Cron", "Study template", "State", "Next due", "Last fired", ""],
        items.map((s) => {
          const button = h("button.secondary", { type: "button", class: "toggle" }, s.enabled ? "Pause" : "Resume");
          button.addEventListener("click", () => toggle(s, button));
          const studies = s.studies || [];
          const lastId = studies.length ? studies[studies.length - 1] : null;
          const last = lastId !== null
            ? h("a", { href: `#/studies/${encodeURIComponent(lastId)}` }, `${date(s.last_fired_at)} (study ${lastId})`)
            : date(s.last_fired_at);
          return h(
            "tr",
            { dataset: { id: String(s.id) } },
            h("td", s.name || `Schedule ${s.id}`),
            h("td", h("code", s.cron)),
            h("td", s.template?.name || "—", s.template?.array ? ` (${s.template.array})` : ""),
            h("td", badge(s.enabled ? "active" : "paused")),
            h("td.nowrap", s.enabled ? date(s.next_due_at) : "paused"),
            h("td.nowrap", last),
            h("td", button),
          );
        }),
        { class: "schedules" },
      ),
    );
  }

  clear(root, h("section.card", h("h1", "Schedules"), list), form);
  load();
  return () => {
    alive = false;
  };
}
