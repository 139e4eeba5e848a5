// The statecharts over time: one row per chart, its active leaf as coloured segments, events as
// marks; hovering a segment names the transition that entered it and where it is written.

const PALETTE = ['#cfe2f3', '#d9ead3', '#fff2cc', '#f4cccc', '#d9d2e9', '#fce5cd', '#d0e0e3',
                 '#ead1dc'];

function leafName(fqn) {
  const parts = fqn.split('.');
  return parts[parts.length - 1];
}

export function buildTimeline(container, data) {
  const box = document.createElement('div');
  box.id = 'charts';
  const title = document.createElement('h3');
  title.textContent = 'Statecharts';
  box.append(title);
  const t0 = data.replay.t[0] || 0;
  const t1 = Math.max(data.outcome.time, data.replay.t[data.replay.t.length - 1] || 0, t0 + 1e-9);
  const span = t1 - t0;
  const pct = t => `${(100 * (t - t0)) / span}%`;
  const rows = [];
  const colors = new Map();
  const colorOf = state => {
    if (!colors.has(state)) colors.set(state, PALETTE[colors.size % PALETTE.length]);
    return colors.get(state);
  };
  for (const chart of data.charts) {
    const row = document.createElement('div');
    row.className = 'chart-row';
    row.dataset.chart = chart.name;
    const name = document.createElement('div');
    name.className = 'chart-name';
    name.textContent = chart.name;
    const lane = document.createElement('div');
    lane.className = 'chart-lane';
    for (const s of chart.segments) {
      const seg = document.createElement('div');
      seg.className = 'segment';
      seg.dataset.state = s.state;
      seg.style.left = pct(s.t0);
      seg.style.width = `${Math.max(0.2, (100 * (s.t1 - s.t0)) / span)}%`;
      seg.style.background = colorOf(leafName(s.state));
      seg.textContent = leafName(s.state);
      // `via`: the state the entering transition left, when it lasted less than a cycle.
      const via = s.via ? `entered from ${s.via} (after ${s.from})`
                        : s.from ? `entered from ${s.from}` : 'initial state';
      const where = s.where ? ` (${s.where})` : '';
      seg.title = `${s.state}\n${s.t0.toFixed(3)} s – ${s.t1.toFixed(3)} s\n${via}${where}`;
      lane.append(seg);
    }
    for (const e of chart.events || []) {
      const mark = document.createElement('div');
      mark.className = 'event';
      mark.style.left = pct(e.t);
      mark.title = `${e.name} at ${e.t.toFixed(3)} s`;
      lane.append(mark);
    }
    const cursor = document.createElement('div');
    cursor.className = 'cursor';
    lane.append(cursor);
    row.append(name, lane);
    box.append(row);
    rows.push({ chart, cursor });
  }
  container.append(box);
  return {
    cursor: t => { for (const r of rows) r.cursor.style.left = pct(Math.min(Math.max(t, t0), t1)); },
    // The last state of each chart, for tests: {chart: fully qualified state}.
    states: () => Object.fromEntries(data.charts.map(c => [c.name,
      c.segments.length ? c.segments[c.segments.length - 1].state : null])),
  };
}
