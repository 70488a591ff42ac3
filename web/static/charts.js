// Every chart of the dashboard, drawn by plotly.js (web/static/vendor/plotly.min.js).

import { sig } from "./ui.js";

const COLORS = ["#1f5fa8", "#c2571a", "#2e8540", "#8a3ea8", "#b8860b", "#00838f", "#a83e5c"];
const FONT = { family: "system-ui, -apple-system, 'Segoe UI', Roboto, sans-serif", size: 12, color: "#1d2733" };

function plotly() {
  if (!window.Plotly) throw new Error("plotly.js did not load (/static/vendor/plotly.min.js)");
  return window.Plotly;
}

function narrow(el) {
  return (el.clientWidth || window.innerWidth) < 560;
}

function baseLayout(el, extra = {}) {
  return {
    font: FONT,
    paper_bgcolor: "#ffffff",
    plot_bgcolor: "#ffffff",
    margin: { l: 56, r: 16, t: 40, b: 48 },
    hovermode: "closest",
    showlegend: true,
    legend: { orientation: "h", x: 0, y: 1.02, xanchor: "left", yanchor: "bottom" },
    height: narrow(el) ? 300 : 340,
    ...extra,
  };
}

const CONFIG = { responsive: true, displaylogo: false, modeBarButtonsToRemove: ["select2d", "lasso2d"] };

function draw(el, data, layout) {
  el.classList.add("chart");
  // on a phone the mode bar would sit on the legend; pinch-zoom does its work there
  return plotly().newPlot(el, data, layout, narrow(el) ? { ...CONFIG, displayModeBar: false } : CONFIG);
}

// A chart whose layout depends on the width (panels per row, height) is drawn again when the
// window crosses the phone/desktop threshold; plotly's own `responsive` only rescales it.
const redraws = new WeakMap();
function remember(el, narrowNow, again) {
  redraws.set(el, { narrow: narrowNow, again });
}

let resizeTimer = null;
window.addEventListener("resize", () => {
  clearTimeout(resizeTimer);
  resizeTimer = setTimeout(() => {
    for (const el of document.querySelectorAll(".chart")) {
      const r = redraws.get(el);
      if (r && r.narrow !== narrow(el)) r.again();
    }
  }, 200);
});

export function purge(root) {
  if (!window.Plotly) return;
  for (const el of root.querySelectorAll(".chart")) window.Plotly.purge(el);
}

function axisName(i) {
  return i === 0 ? "" : String(i + 1);
}

/**
 * Main-effects plot: one panel per factor, the mean of `metric` at each level.
 * @param {{name, unit, levels}[]} factors
 * @param {{[name]: {means: number[]}}} tableByFactor  response table (S/N or mean)
 */
export function mainEffects(el, factors, tableByFactor, yTitle, grand) {
  remember(el, narrow(el), () => mainEffects(el, factors, tableByFactor, yTitle, grand));
  const n = factors.length;
  const cols = narrow(el) ? Math.min(2, n) : Math.min(4, n);
  const rows = Math.ceil(n / cols);
  const data = [];
  const layout = baseLayout(el, {
    showlegend: false,
    grid: { rows, columns: cols, pattern: "independent", xgap: 0.12, ygap: 0.28 },
    height: rows * (narrow(el) ? 190 : 230) + 40,
    margin: { l: 56, r: 12, t: 28, b: 40 },
    annotations: [],
  });
  let lo = Infinity;
  let hi = -Infinity;
  factors.forEach((f) => {
    for (const m of tableByFactor[f.name]?.means || []) {
      if (Number.isFinite(m)) {
        lo = Math.min(lo, m);
        hi = Math.max(hi, m);
      }
    }
  });
  const pad = (hi - lo) * 0.12 || 1;
  factors.forEach((f, i) => {
    const ax = axisName(i);
    const means = tableByFactor[f.name]?.means || [];
    const x = f.levels.map((v) => `${sig(v)}${f.unit ? ` ${f.unit}` : ""}`);
    data.push({
      type: "scatter",
      mode: "lines+markers",
      x,
      y: means,
      name: f.name,
      xaxis: `x${ax}`,
      yaxis: `y${ax}`,
      line: { color: COLORS[0], width: 2 },
      marker: { size: 8 },
      hovertemplate: `${f.name} = %{x}<br>${yTitle} %{y:.3f}<extra></extra>`,
    });
    if (Number.isFinite(grand)) {
      data.push({
        type: "scatter",
        mode: "lines",
        x: [x[0], x[x.length - 1]],
        y: [grand, grand],
        xaxis: `x${ax}`,
        yaxis: `y${ax}`,
        line: { color: "#8795a1", width: 1, dash: "dot" },
        hoverinfo: "skip",
      });
    }
    layout[`xaxis${ax}`] = { title: { text: f.name, standoff: 4 }, type: "category", automargin: true };
    layout[`yaxis${ax}`] = {
      range: [lo - pad, hi + pad],
      title: { text: i % cols === 0 ? yTitle : "" },
      zeroline: false,
      automargin: true,
    };
  });
  return draw(el, data, layout);
}

/** Interaction plot of A×B: one line per level of B over the levels of A. */
export function interaction(el, fa, fb, cells, yTitle) {
  remember(el, narrow(el), () => interaction(el, fa, fb, cells, yTitle));
  const data = fb.levels.map((lb, j) => ({
    type: "scatter",
    mode: "lines+markers",
    name: `${fb.name} = ${sig(lb)}${fb.unit ? ` ${fb.unit}` : ""}`,
    x: fa.levels.map((la) => `${sig(la)}${fa.unit ? ` ${fa.unit}` : ""}`),
    y: fa.levels.map((_, i) => cells[i][j]),
    line: { color: COLORS[j % COLORS.length], width: 2 },
    marker: { size: 8 },
    connectgaps: false,
  }));
  return draw(
    el,
    data,
    baseLayout(el, {
      xaxis: { title: { text: fa.name }, type: "category" },
      yaxis: { title: { text: yTitle }, zeroline: false },
    }),
  );
}

/** Horizontal bars: raw and pure percentage contribution per ANOVA source. */
export function contributions(el, sources, raw, pure) {
  remember(el, narrow(el), () => contributions(el, sources, raw, pure));
  const data = [
    {
      type: "bar",
      orientation: "h",
      name: "pure contribution %",
      y: sources,
      x: pure,
      marker: { color: COLORS[0] },
      hovertemplate: "%{y}: %{x:.2f} % (pure)<extra></extra>",
    },
    {
      type: "bar",
      orientation: "h",
      name: "raw contribution %",
      y: sources,
      x: raw,
      marker: { color: "#9fb8d6" },
      hovertemplate: "%{y}: %{x:.2f} % (raw)<extra></extra>",
    },
  ];
  return draw(
    el,
    data,
    baseLayout(el, {
      barmode: "group",
      height: Math.max(220, sources.length * 44 + 110),
      xaxis: { title: { text: "contribution (%)" }, rangemode: "tozero" },
      yaxis: { autorange: "reversed", automargin: true, type: "category" },
      margin: { l: 70, r: 16, t: 40, b: 48 },
    }),
  );
}

/** Force–time plot with the steady window shaded. */
export function forces(el, series, window, steady) {
  remember(el, narrow(el), () => forces(el, series, window, steady));
  const data = [
    {
      type: "scatter",
      mode: "lines",
      name: "F_c (N/mm)",
      x: series.time_s.map((t) => t * 1e6),
      y: series.fc_n_per_mm,
      line: { color: COLORS[0], width: 1.5 },
    },
    {
      type: "scatter",
      mode: "lines",
      name: "F_t (N/mm)",
      x: series.time_s.map((t) => t * 1e6),
      y: series.ft_n_per_mm,
      line: { color: COLORS[1], width: 1.5 },
    },
  ];
  const shapes = [];
  const annotations = [];
  if (Array.isArray(window) && window.length === 2 && window.every((v) => Number.isFinite(v))) {
    shapes.push({
      type: "rect",
      xref: "x",
      yref: "paper",
      x0: window[0] * 1e6,
      x1: window[1] * 1e6,
      y0: 0,
      y1: 1,
      fillcolor: "rgba(46,133,64,0.12)",
      line: { width: 0 },
      layer: "below",
    });
    annotations.push({
      xref: "x",
      yref: "paper",
      x: ((window[0] + window[1]) / 2) * 1e6,
      y: 0.98,
      yanchor: "top",
      text: "steady window",
      showarrow: false,
      font: { size: 11, color: "#2e8540" },
    });
    for (const [key, color] of [
      ["fc", COLORS[0]],
      ["ft", COLORS[1]],
    ]) {
      const v = steady?.[`${key}_n_per_mm`];
      if (Number.isFinite(v)) {
        shapes.push({
          type: "line",
          xref: "x",
          yref: "y",
          x0: window[0] * 1e6,
          x1: window[1] * 1e6,
          y0: v,
          y1: v,
          line: { color, width: 1.5, dash: "dash" },
        });
      }
    }
  }
  return draw(
    el,
    data,
    baseLayout(el, {
      shapes,
      annotations,
      xaxis: { title: { text: "time (µs)" }, zeroline: false },
      yaxis: { title: { text: "force per unit width (N/mm)" }, zeroline: true },
      margin: { l: 60, r: 16, t: 44, b: 48 },
    }),
  );
}

/** Machined-surface profile with its least-squares mean line. */
export function profile(el, prof) {
  remember(el, narrow(el), () => profile(el, prof));
  const data = [
    {
      type: "scatter",
      mode: "lines+markers",
      name: "surface y (µm)",
      x: prof.x_mm,
      y: prof.y_um,
      line: { color: COLORS[0], width: 1.5 },
      marker: { size: 4 },
    },
    {
      type: "scatter",
      mode: "lines",
      name: "mean line",
      x: prof.x_mm,
      y: prof.mean_line_um,
      line: { color: COLORS[1], width: 1.5, dash: "dash" },
    },
  ];
  return draw(
    el,
    data,
    baseLayout(el, {
      xaxis: { title: { text: "x (mm)" }, zeroline: false },
      yaxis: { title: { text: "height (µm)" }, zeroline: false },
    }),
  );
}
