// The railstab dashboard (docs/dashboard.md): the job list from the
// /events/jobs stream, one job's record from /api/jobs/ID and its events
// from /events?job=ID, plotted with uPlot.
const params = new URLSearchParams(location.search);
const token = params.get('token');

function withToken(url) {
  if (!token) return url;
  return url + (url.includes('?') ? '&' : '?') + 'token=' + encodeURIComponent(token);
}

const $ = (selector) => document.querySelector(selector);

let uPlot = null;
try {
  uPlot = (await import('./vendor/uPlot.esm.js')).default;
} catch (error) {
  $('#plot-missing').hidden = false;
  document.body.dataset.plotLibrary = 'missing';
}
if (uPlot) document.body.dataset.plotLibrary = 'uplot';

const TERMINAL = new Set(['SUCCEEDED', 'FAILED', 'CANCELLED', 'INTERRUPTED']);
const MAX_TH_SERIES = 4;        // columns of the time history plotted
const MAX_FRONT_SERIES = 6;     // generations drawn: the first, the newest, some between

// ---- the job list ----------------------------------------------------

let selectedId = params.get('job');
let jobs = [];

function formatEta(job) {
  const eta = Number(job.etaS || 0);
  return job.state === 'RUNNING' && eta > 0 ? eta.toFixed(1) + ' s' : '';
}

function renderJobs() {
  const body = $('#jobs tbody');
  body.replaceChildren();
  for (const job of [...jobs].reverse()) {
    const row = document.createElement('tr');
    row.dataset.jobId = job.id;
    row.dataset.state = job.state;
    row.dataset.kind = job.kind;
    if (job.id === selectedId) row.classList.add('selected');
    const cells = [job.id, job.name, job.kind, job.state, null, formatEta(job)];
    cells.forEach((text, i) => {
      const cell = document.createElement('td');
      if (i === 3) cell.className = 'state-' + job.state;
      if (i === 4) {
        const bar = document.createElement('progress');
        bar.max = 1;
        bar.value = Number(job.progress || 0);
        cell.append(bar, ' ' + Math.round(100 * Number(job.progress || 0)) + '%');
      } else {
        cell.textContent = text;
      }
      row.append(cell);
    });
    row.addEventListener('click', () => select(job.id));
    body.append(row);
  }
}

function connectJobs() {
  const source = new EventSource(withToken('/events/jobs'));
  const status = $('#connection');
  source.addEventListener('open', () => {
    status.dataset.state = 'open';
    status.textContent = 'live';
  });
  source.addEventListener('error', () => {
    status.dataset.state = 'error';
    status.textContent = 'disconnected, retrying…';
  });
  source.addEventListener('jobs', (message) => {
    const list = JSON.parse(message.data);
    jobs = list.jobs;
    $('#queue').textContent = `${list.running} running, ${list.queued} queued`;
    renderJobs();
    if (selectedId && !current && jobs.some((j) => j.id === selectedId)) select(selectedId);
  });
}

// ---- plots -----------------------------------------------------------

// Tick labels with three significant digits (uPlot's default rounds
// millimetres and m·rad hypervolumes to 0).
function ticks(u, splits) {
  return splits.map((v) => {
    if (v == null) return '';
    const a = Math.abs(v);
    return a === 0 || (a >= 1e-3 && a < 1e5) ? String(Number(v.toPrecision(3))) : v.toExponential(2);
  });
}

function plotWidth(element) {
  return Math.max(320, element.clientWidth || element.parentElement.clientWidth || 640);
}

class TimeHistoryPlot {
  constructor(element) {
    this.element = element;
    this.columns = null;
    this.data = null;
    this.chunks = 0;
    this.plot = null;
  }
  // Rows of a time_history chunk (first column t) or of HIL telemetry.
  append(columns, rows) {
    if (!this.columns) {
      this.columns = columns.slice(0, MAX_TH_SERIES + 1);
      this.data = this.columns.map(() => []);
      $('#th-block').hidden = false;
      $('#th-info').textContent = columns.length - 1 > MAX_TH_SERIES
        ? `(${MAX_TH_SERIES} of ${columns.length - 1} signals)` : '';
    }
    for (const row of rows) {
      this.columns.forEach((_, i) => this.data[i].push(Number(row[i])));
    }
    this.chunks += 1;
    this.element.dataset.points = String(this.data[0].length);
    this.element.dataset.chunks = String(this.chunks);
    this.draw();
  }
  draw() {
    if (!uPlot) return;
    if (!this.plot) {
      const palette = ['#1f77b4', '#d62728', '#2ca02c', '#9467bd', '#ff7f0e'];
      this.plot = new uPlot({
        width: plotWidth(this.element), height: 260,
        scales: { x: { time: false } },
        axes: [{ label: 't (s)' }, { values: ticks, size: 70 }],
        series: [{ label: 't' }, ...this.columns.slice(1).map((name, i) => ({
          label: name, stroke: palette[i % palette.length], width: 1.2,
        }))],
      }, this.data, this.element);
    } else {
      this.plot.setData(this.data);
    }
  }
}

class OptimisationPlots {
  constructor(frontElement, hvElement) {
    this.frontElement = frontElement;
    this.hvElement = hvElement;
    this.fronts = [];   // {generation, points}
    this.hv = [[], []];
    this.front = null;
    this.hvPlot = null;
    this.shown = '';
  }
  add(front) {
    $('#opt-block').hidden = false;
    const points = (front.points || []).map((p) => [Number(p.yS), Number(p.phiS)]);
    const generation = Number(front.generation || 0);
    this.fronts.push({ generation, points });
    this.hv[0].push(generation);
    this.hv[1].push(Number(front.hypervolume || 0));
    this.frontElement.dataset.generations = String(this.fronts.length);
    this.frontElement.dataset.lastGeneration = String(generation);
    this.frontElement.dataset.lastPoints = String(points.length);
    this.hvElement.dataset.points = String(this.hv[0].length);
    $('#front-info').textContent = `generation ${generation}: ${points.length} points, ` +
      `${Number(front.evaluations || 0)} evaluations, hypervolume ${Number(front.hypervolume || 0).toExponential(3)} m·rad`;
    this.draw();
  }
  chosen() {
    const n = this.fronts.length;
    if (n <= MAX_FRONT_SERIES) return this.fronts;
    const picks = new Set([0, n - 1]);
    for (let k = 1; picks.size < MAX_FRONT_SERIES; k++) {
      picks.add(Math.round((k * (n - 1)) / (MAX_FRONT_SERIES - 1)));
    }
    return [...picks].sort((a, b) => a - b).map((i) => this.fronts[i]);
  }
  draw() {
    if (!uPlot) return;
    // One x axis for every front: the union of their y_s, each front's
    // phi_s where it has a point (gaps spanned).
    const fronts = this.chosen();
    const xs = [...new Set(fronts.flatMap((f) => f.points.map((p) => p[0])))].sort((a, b) => a - b);
    const index = new Map(xs.map((x, i) => [x, i]));
    const data = [xs, ...fronts.map((f) => {
      const ys = new Array(xs.length).fill(null);
      for (const [x, y] of f.points) ys[index.get(x)] = y;
      return ys;
    })];
    const key = fronts.map((f) => f.generation).join(',');
    if (!this.front || key !== this.shown) {
      if (this.front) this.front.destroy();
      const last = fronts.length - 1;
      this.front = new uPlot({
        width: plotWidth(this.frontElement), height: 280,
        scales: { x: { time: false } },
        axes: [{ label: 'y_s (m)', values: ticks }, { label: 'phi_s (rad)', values: ticks, size: 80 }],
        series: [{ label: 'y_s' }, ...fronts.map((f, i) => ({
          label: `gen ${f.generation}`,
          stroke: i === last ? '#d62728' : `hsl(210, 60%, ${75 - (40 * i) / Math.max(1, last)}%)`,
          width: i === last ? 2 : 1, spanGaps: true, points: { show: true, size: 4 },
        }))],
      }, data, this.frontElement);
      this.shown = key;
    } else {
      this.front.setData(data);
    }
    if (!this.hvPlot) {
      this.hvPlot = new uPlot({
        width: plotWidth(this.hvElement), height: 200,
        scales: { x: { time: false } },
        axes: [{ label: 'generation' }, { label: 'hypervolume (m·rad)', values: ticks, size: 90 }],
        series: [{ label: 'generation' }, { label: 'hypervolume', stroke: '#2ca02c', width: 1.5,
          points: { show: true, size: 4 } }],
      }, this.hv, this.hvElement);
    } else {
      this.hvPlot.setData(this.hv);
    }
  }
}

// ---- one job ---------------------------------------------------------

let current = null;   // { id, source, th, opt }

function resetPlots() {
  for (const id of ['#th-plot', '#front-plot', '#hv-plot']) {
    const element = $(id);
    element.replaceChildren();
    for (const key of Object.keys(element.dataset)) element.dataset[key] = '0';
  }
  $('#th-block').hidden = true;
  $('#opt-block').hidden = true;
  $('#hil-block').hidden = true;
  $('#log').textContent = '';
  $('#job-dropped').textContent = '';
}

function flatten(prefix, value, out) {
  if (value !== null && typeof value === 'object' && !Array.isArray(value)) {
    for (const [k, v] of Object.entries(value)) flatten(prefix ? `${prefix}.${k}` : k, v, out);
  } else if (Array.isArray(value)) {
    if (value.length <= 6 && value.every((v) => typeof v !== 'object')) out.push([prefix, value.join(', ')]);
    else out.push([prefix, `[${value.length} entries]`]);
  } else {
    out.push([prefix, String(value)]);
  }
}

function showRecord(job, streamed) {
  // The event stream's state is the newer one while it replays history.
  if (!streamed) {
    $('#job-state').textContent = job.state;
    $('#job-state').dataset.state = job.state;
    $('#job-message').textContent = job.message || '';
    $('#job-progress').textContent = Math.round(100 * Number(job.progress || 0)) + '%';
  }
  const rows = [];
  if (job.summary) flatten('', job.summary, rows);
  const body = $('#summary tbody');
  body.replaceChildren(...rows.slice(0, 80).map(([k, v]) => {
    const row = document.createElement('tr');
    const key = document.createElement('td');
    const value = document.createElement('td');
    key.textContent = k;
    value.textContent = v;
    row.append(key, value);
    return row;
  }));
  $('#summary').dataset.rows = String(rows.length);
  const files = $('#files');
  files.replaceChildren(...(job.resultFiles || []).map((f) => {
    const item = document.createElement('li');
    const link = document.createElement('a');
    link.href = withToken(`/api/jobs/${encodeURIComponent(job.id)}/files/${encodeURIComponent(f.name)}`);
    link.textContent = f.name;
    link.download = f.name;
    item.append(link, ` (${Number(f.sizeBytes || 0)} bytes)`);
    return item;
  }));
  files.dataset.count = String((job.resultFiles || []).length);
}

async function loadRecord(id) {
  const response = await fetch(withToken(`/api/jobs/${encodeURIComponent(id)}`));
  if (!response.ok) return;
  const job = await response.json();
  if (current && current.id === id) showRecord(job, current.sawState);
}

function onEvent(state, event) {
  state.events += 1;
  $('#job-events').textContent = String(state.events);
  // Delay from the event's publication by the job to its arrival here (the
  // store writer's batch, the stream, the browser); large for history.
  const delay = Date.now() - Date.parse(event.time);
  if (Number.isFinite(delay)) {
    const latency = $('#job-latency');
    latency.dataset.ms = String(delay);
    latency.textContent = `(latest ${delay} ms after the server published it)`;
  }
  if (event.timeHistory) {
    const chunk = event.timeHistory;
    state.th.append(chunk.columns, (chunk.rows || []).map((r) => r.values || []));
  } else if (event.hilTelemetry) {
    const t = event.hilTelemetry;
    state.th.append(['t', ...(t.names || [])], [[t.tEnd, ...(t.last || [])]]);
  } else if (event.paretoFront) {
    state.opt.add(event.paretoFront);
  } else if (event.progress) {
    $('#job-progress').textContent = Math.round(100 * Number(event.progress.fraction || 0)) + '%';
  } else if (event.stateChange) {
    state.sawState = true;
    $('#job-state').textContent = event.stateChange.state;
    $('#job-state').dataset.state = event.stateChange.state;
    $('#job-message').textContent = event.stateChange.message || '';
    if (TERMINAL.has(event.stateChange.state)) loadRecord(state.id);
  } else if (event.summary) {
    loadRecord(state.id);
  } else if (event.log) {
    $('#log').textContent += `[${event.log.level}] ${event.log.text}\n`;
  } else if (event.hilTiming) {
    $('#hil-block').hidden = false;
    const t = event.hilTiming;
    $('#hil-timing').textContent = `t ${Number(t.t).toFixed(2)} s, ${t.cycles} cycles: lateness p50 ` +
      `${t.latenessP50Us} µs, p99 ${t.latenessP99Us} µs, max ${t.latenessMaxUs} µs; ` +
      `exec p99 ${t.execP99Us} µs; overruns ${t.overruns}, rx missed ${t.rxMissed}`;
  } else if (event.hilState) {
    $('#log').textContent += `[hil] ${event.hilState.state} ${event.hilState.detail || ''}\n`;
  } else if (event.hilFault) {
    $('#log').textContent += `[hil fault] ${event.hilFault.reason}\n`;
  }
}

function select(id) {
  if (current) current.source.close();
  selectedId = id;
  const url = new URL(location.href);
  url.searchParams.set('job', id);
  history.replaceState(null, '', url);
  renderJobs();
  resetPlots();
  $('#job').hidden = false;
  $('#job-id').textContent = id;
  const job = jobs.find((j) => j.id === id);
  $('#job-kind').textContent = job ? job.kind : '';
  const state = {
    id, events: 0, dropped: 0,
    th: new TimeHistoryPlot($('#th-plot')),
    opt: new OptimisationPlots($('#front-plot'), $('#hv-plot')),
  };
  // EventSource resumes after a drop with Last-Event-ID: no gap, no repeat.
  state.source = new EventSource(withToken(`/events?job=${encodeURIComponent(id)}&from=1`));
  state.source.addEventListener('job', (message) => onEvent(state, JSON.parse(message.data)));
  state.source.addEventListener('dropped', (message) => {
    state.dropped += JSON.parse(message.data).count;
    $('#job-dropped').textContent = `(${state.dropped} plot events skipped: the page fell behind)`;
  });
  state.source.addEventListener('end', () => {
    state.source.close();
    $('#job').dataset.stream = 'ended';
  });
  $('#job').dataset.stream = 'open';
  current = state;
  loadRecord(id);
}

connectJobs();
