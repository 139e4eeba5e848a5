// The browser report of an itasc run. `itasc report` writes one HTML file holding this bundle,
// its stylesheet and the run's data (a JSON block, id "itasc-data"); everything below works
// offline from that file alone.
import * as THREE from 'three';
import { OrbitControls } from 'three/examples/jsm/controls/OrbitControls.js';
import URDFLoader from 'urdf-loader';
import uPlot from 'uplot';

import { buildScene } from './scene.js';
import { buildTimeline } from './charts.js';

const COLORS = ['#1f77b4', '#d62728', '#2ca02c', '#ff7f0e', '#9467bd', '#8c564b', '#e377c2',
                '#7f7f7f', '#bcbd22', '#17becf'];

function el(tag, attrs = {}, ...children) {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (k === 'class') e.className = v;
    else if (k === 'text') e.textContent = v;
    else e.setAttribute(k, v);
  }
  for (const c of children) e.append(c);
  return e;
}

function fmt(x, digits = 4) {
  if (x === null || x === undefined || Number.isNaN(x)) return '–';
  return Number(x).toFixed(digits);
}

// Index of the last sample at or before t (times ascending).
function sampleAt(times, t) {
  let lo = 0, hi = times.length - 1;
  if (hi < 0 || t <= times[0]) return 0;
  if (t >= times[hi]) return hi;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (times[mid] <= t) lo = mid; else hi = mid;
  }
  return lo;
}

function header(data) {
  const o = data.outcome;
  const box = el('header', { id: 'summary' });
  box.append(el('h1', { text: `${data.model.name}` }));
  box.append(el('div', { class: 'file', text: data.model.file }));
  const verdict = o.completed ? 'completed' : (o.stopped_by_duration ? 'duration elapsed' : 'failed');
  box.append(el('div', { id: 'outcome', class: `outcome ${o.completed ? 'ok' : 'bad'}`,
                         text: `${verdict}: final state ${o.final_state} at t = ${fmt(o.time, 3)} s ` +
                               `(${o.cycles} cycles, period ${fmt(o.period * 1000, 3)} ms)` }));
  const table = el('table', { id: 'task-summary' });
  table.append(el('tr', {}, el('th', { text: 'task' }), el('th', { text: 'priority' }),
                  el('th', { text: 'final error' }), el('th', { text: 'largest error' }),
                  el('th', { text: 'enabled at end' })));
  for (const t of data.tasks) {
    const s = data.series.tasks[t.name];
    const last = s.error.max[s.error.max.length - 1];
    const peak = s.error.max.reduce((a, b) => Math.max(a, b), 0);
    const unit = t.feature ? ' m' : '';
    table.append(el('tr', {}, el('td', { text: t.name }), el('td', { text: String(t.priority) }),
                    el('td', { text: fmt(last, 5) + unit }), el('td', { text: fmt(peak, 5) + unit }),
                    el('td', { text: s.enabled_at_end ? 'yes' : 'no' })));
  }
  box.append(table);
  for (const line of data.outcome.summary || []) box.append(el('div', { class: 'line', text: line }));
  return box;
}

// A plot of min/max envelopes on the decimated time axis. `series`: [{label, min, max}].
function envelopePlot(container, title, t, series, opts = {}) {
  const wrap = el('div', { class: 'plot', 'data-title': title });
  wrap.append(el('h3', { text: title }));
  container.append(wrap);
  const cols = [t];
  const uSeries = [{}];
  series.forEach((s, i) => {
    const color = COLORS[i % COLORS.length];
    cols.push(s.max);
    uSeries.push({ label: s.label, stroke: color, width: 1, points: { show: false } });
  });
  const width = Math.max(300, container.clientWidth - 20);
  const plot = new uPlot({
    width, height: opts.height || 180,
    cursor: { sync: { key: 'itasc' }, drag: { x: false, y: false } },
    scales: { x: { time: false }, y: opts.range ? { range: opts.range } : {} },
    axes: [{ label: 't (s)' }, { label: opts.unit || '' }],
    series: uSeries,
    hooks: opts.bands ? { drawClear: [u => drawBands(u, opts.bands)] } : {},
  }, cols, wrap);
  plot.itascSeries = series.map(s => s.label);
  return plot;
}

// Shaded regions of y (joint limits): [{from, to, color}].
function drawBands(u, bands) {
  const ctx = u.ctx;
  ctx.save();
  for (const b of bands) {
    const y0 = u.valToPos(Math.min(b.to, u.scales.y.max), 'y', true);
    const y1 = u.valToPos(Math.max(b.from, u.scales.y.min), 'y', true);
    ctx.fillStyle = b.color;
    ctx.fillRect(u.bbox.left, Math.min(y0, y1), u.bbox.width, Math.abs(y1 - y0));
  }
  ctx.restore();
}

function plots(container, data) {
  const s = data.series;
  const t = s.t;
  const made = [];
  const tasks = data.tasks.map(task => ({ label: task.name, max: s.tasks[task.name].error.max }));
  made.push(envelopePlot(container, 'Task errors (feature tasks: position, m; joint tasks: largest joint error)', t, tasks));
  const feature = data.tasks.filter(task => task.feature);
  if (feature.length > 0) {
    made.push(envelopePlot(container, 'Orientation errors (rad)', t,
                           feature.map(task => ({ label: task.name, max: s.tasks[task.name].orientation.max }))));
  }
  // Joints relative to their limits: 0 the lower limit, 1 the upper one; outside is shaded.
  const bands = [{ from: -10, to: 0, color: 'rgba(214,39,40,0.15)' },
                 { from: 1, to: 10, color: 'rgba(214,39,40,0.15)' }];
  made.push(envelopePlot(container, 'Joint positions within their limits (0 = lower, 1 = upper)', t,
                         data.joints.names.map((n, j) => ({ label: n, max: s.q_rel.max[j], min: s.q_rel.min[j] })),
                         { bands, range: [-0.05, 1.05] }));
  const vbands = [{ from: -10, to: -1, color: 'rgba(214,39,40,0.15)' },
                  { from: 1, to: 10, color: 'rgba(214,39,40,0.15)' }];
  made.push(envelopePlot(container, 'Joint velocities against their limits (|q̇| / q̇max)', t,
                         data.joints.names.map((n, j) => ({ label: n, max: s.qdot_rel.max[j], min: s.qdot_rel.min[j] })),
                         { bands: vbands, range: [-1.1, 1.1] }));
  if (s.solver && s.solver.levels.length > 0) {
    made.push(envelopePlot(container, 'Solver: residual norm per priority level', t,
                           s.solver.levels.map((lv, i) => ({ label: levelLabel(lv, i), max: lv.max }))));
  }
  made.push(envelopePlot(container, 'Clamps (joints the driver had to clamp, per cycle)', t,
                         [{ label: 'clamps', max: s.clamps.max }], { height: 120 }));
  return made;
}

// A level's legend says when its solve was not ok (infeasible, singular, ...): a residual alone
// does not tell a sacrificed task from a failed solve.
function levelLabel(lv, i) {
  if (!lv.not_ok) return `level ${i + 1}`;
  const n = lv.not_ok;
  return `level ${i + 1} (${n.first} at ${n.first_time.toFixed(3)} s, not ok in ${n.cycles} cycles)`;
}

function controls(data, onSeek) {
  const t0 = data.replay.t[0] || 0;
  const t1 = data.replay.t[data.replay.t.length - 1] || 0;
  const bar = el('div', { id: 'timeline' });
  const play = el('button', { id: 'play', text: '▶ play' });
  const slider = el('input', { id: 'time', type: 'range', min: String(t0), max: String(t1),
                               step: String(Math.max((t1 - t0) / 5000, 1e-6)), value: String(t0) });
  const speed = el('select', { id: 'speed' });
  for (const v of [0.25, 0.5, 1, 2, 5, 10]) {
    const o = el('option', { value: String(v), text: `${v}×` });
    if (v === 1) o.selected = true;
    speed.append(o);
  }
  const label = el('span', { id: 'time-label', text: `t = ${fmt(t0, 3)} s` });
  bar.append(play, slider, speed, label);
  let playing = false, last = 0;
  const frame = now => {
    if (!playing) return;
    const dt = (now - last) / 1000;
    last = now;
    let t = Number(slider.value) + dt * Number(speed.value);
    if (t >= t1) { t = t1; playing = false; play.textContent = '▶ play'; }
    slider.value = String(t);
    onSeek(t);
    if (playing) requestAnimationFrame(frame);
  };
  play.addEventListener('click', () => {
    playing = !playing;
    play.textContent = playing ? '❚❚ pause' : '▶ play';
    if (playing) {
      if (Number(slider.value) >= t1) slider.value = String(t0);
      last = performance.now();
      requestAnimationFrame(frame);
    }
  });
  slider.addEventListener('input', () => onSeek(Number(slider.value)));
  return { bar, slider, label, t0, t1 };
}

function main() {
  const started = performance.now();
  const marks = { start: started };
  const data = JSON.parse(document.getElementById('itasc-data').textContent);
  marks.parsed = performance.now();
  const root = document.getElementById('app');
  root.append(header(data));

  const viewRow = el('div', { class: 'row' });
  const view = el('div', { id: 'view' });
  const side = el('div', { id: 'side' });
  viewRow.append(view, side);
  root.append(viewRow);

  const scene = buildScene(THREE, OrbitControls, URDFLoader, view, data);
  marks.scene = performance.now();
  const timeline = buildTimeline(side, data);
  let plotList = [];
  const ctl = controls(data, t => seek(t));
  root.insertBefore(ctl.bar, viewRow);
  const plotBox = el('div', { id: 'plots' });
  root.append(plotBox);
  plotList = plots(plotBox, data);
  marks.plots = performance.now();

  const seriesT = data.series.t;
  function seek(t) {
    const i = sampleAt(data.replay.t, t);
    scene.show(i);
    timeline.cursor(t);
    ctl.label.textContent = `t = ${fmt(t, 3)} s`;
    const k = sampleAt(seriesT, t);
    for (const p of plotList) p.setCursor({ left: p.valToPos(seriesT[k], 'x'), top: -1 });
    current.t = t;
    current.sample = i;
  }
  const current = { t: ctl.t0, sample: 0 };
  seek(ctl.t0);

  // For tests and scripts: the state of the page, read-only.
  window.itascReport = {
    seek: t => { ctl.slider.value = String(t); seek(t); return current.t; },
    end: () => ctl.t1,
    links: () => scene.linkNames(),
    objectJoint: name => scene.jointValue(name),
    plotSeries: () => plotList.map(p => ({ title: p.root.parentNode.dataset.title, series: p.itascSeries })),
    chartStates: () => timeline.states(),
    loadMs: 0,
  };
  scene.render();
  window.itascReport.loadMs = performance.now() - started;
  // Since the navigation began (the page's own clock): what a user waits for.
  window.itascReport.readyMs = performance.now();
  window.itascReport.timings = { ...marks, ready: window.itascReport.readyMs };
  document.body.dataset.ready = '1';
}

window.addEventListener('DOMContentLoaded', () => {
  try {
    main();
  } catch (e) {
    document.body.dataset.ready = 'error';
    const box = document.createElement('pre');
    box.id = 'report-error';
    box.textContent = `The report could not be shown: ${e && e.stack ? e.stack : e}`;
    document.body.prepend(box);
    throw e;
  }
});
