// cabsim instructor console: live view and control of one session. No libraries: canvas only.
'use strict';

const TOKEN = window.CABSIM_TOKEN || '';
const $ = (id) => document.getElementById(id);
const CHART_SPAN_S = 30;

const state = {
  catalog: [], byName: {}, generation: -1, values: {}, time: null, step: -1, ageS: -1, fresh: false,
  wsOpen: false, pausedRequested: false, history: [], map: null, mapImage: null, track: [],
  surfaceNames: [], nextId: 1, pending: {}, rpmMax: 3000, lastTableUpdate: 0,
  hello: null, session: null, thumbs: [], review: null,
  // The running exercise's events by their index (the server's "n"): penalties and messages.
  ex: { session: -1, events: [] }, ended: null,
};

function api(path) {
  return fetch(path, { headers: { Authorization: 'Bearer ' + TOKEN }, cache: 'no-store' }).then((r) => {
    if (!r.ok) throw new Error(path + ': HTTP ' + r.status);
    return r.json();
  });
}

function fmt(v, digits) {
  if (v === null || v === undefined || Number.isNaN(v)) return '—';
  return Number(v).toFixed(digits);
}

function message(text, kind) {
  const li = document.createElement('li');
  li.textContent = new Date().toLocaleTimeString() + '  ' + text;
  if (kind) li.className = kind;
  const ul = $('messages');
  ul.insertBefore(li, ul.firstChild);
  while (ul.children.length > 30) ul.removeChild(ul.lastChild);
}

// ---- the link ----------------------------------------------------------------------------
let ws = null;
function connect() {
  const proto = location.protocol === 'https:' ? 'wss' : 'ws';
  ws = new WebSocket(proto + '://' + location.host + '/ws?token=' + encodeURIComponent(TOKEN));
  ws.onopen = () => { state.wsOpen = true; updateHealth(); };
  ws.onclose = () => {
    state.wsOpen = false;
    updateHealth();
    if (!state.ended) setTimeout(connect, 1000);  // a lost link is retried; an ended session is not
  };
  ws.onerror = () => {};
  ws.onmessage = (ev) => {
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { return; }
    if (m.type === 'telemetry') onTelemetry(m);
    else if (m.type === 'hello') onHello(m);
    else if (m.type === 'exercise') onExerciseEvent(m.session, m.n, m.event);
    else if (m.type === 'ended') onEnded(m);
    else if (m.type === 'ack' || m.type === 'error') onReply(m);
  };
}

// `then` (optional) gets the reply as well as the message list.
function send(cmd, then) {
  if (!ws || ws.readyState !== WebSocket.OPEN) { message('not connected: ' + cmd.cmd + ' not sent', 'error'); return; }
  cmd.id = state.nextId++;
  state.pending[cmd.id] = { cmd, then };
  ws.send(JSON.stringify(cmd));
}

function onHello(m) {
  const first = !state.hello;
  state.hello = m;
  if (first) { loadScenarios(); loadThumbnails(); loadConfigs(); loadRecordings(); }
  $('btn-reset').disabled = !m.reset_available;
  $('btn-reset').title = m.reset_available ? '' : 'reset is not available in this session';
  $('btn-stop').disabled = !m.stop_available;
}

function onReply(m) {
  const entry = state.pending[m.id] || {};
  const cmd = entry.cmd;
  delete state.pending[m.id];
  if (entry.then) entry.then(m);
  if (m.type === 'ack') {
    if (m.cmd === 'pause') state.pausedRequested = true;
    if (m.cmd === 'resume' || m.cmd === 'reset') state.pausedRequested = false;
    message(m.cmd + (m.signal ? ' ' + m.signal + ' = ' + m.value : '') + ': accepted', 'ack');
  } else {
    message((cmd ? cmd.cmd + ': ' : '') + m.error, 'error');
  }
  updateHealth();
}

function onTelemetry(m) {
  if (m.catalog !== state.generation) loadCatalog(m.catalog);
  const previous = state.time;
  state.values = m.signals;
  state.time = m.time_s;
  state.step = m.step;
  state.ageS = m.age_s;
  state.fresh = m.fresh;
  const v = state.values;
  if (previous !== null && m.time_s < previous - 1e-9) { state.history = []; state.track = []; }  // a reset
  if (previous === null || m.time_s > previous) {
    state.history.push({ t: m.time_s, speed: (v['vehicle/speed'] || 0) * 3.6, rpm: v['engine/rpm'] || 0,
      thr: v['input/throttle'] || 0, brk: v['input/brake'] || 0, clu: v['input/clutch'] || 0, steer: v['input/steer'] || 0 });
    while (state.history.length && state.history[0].t < m.time_s - CHART_SPAN_S) state.history.shift();
    const x = v['vehicle/x'], y = v['vehicle/y'];
    if (x !== undefined && y !== undefined) {
      const last = state.track[state.track.length - 1];
      if (!last || Math.hypot(x - last[0], y - last[1]) >= 0.5) state.track.push([x, y]);
      if (state.track.length > 40000) state.track = state.track.filter((_, i) => i % 2 === 0);
    }
  }
  render();
}

function loadCatalog(generation) {
  const newSession = state.generation !== -1;
  state.generation = generation;
  loadSession();
  if (newSession) loadMap();  // another scenario may have another terrain
  api('/api/signals').then((list) => {
    state.catalog = list;
    state.byName = {};
    for (const s of list) state.byName[s.name] = s;
    buildSetForm();
    buildFriction();
    buildConditions();
    buildFaults();
    buildSignalTable();
    buildWheels();
  }).catch((e) => message(e.message, 'error'));
}

// ---- health ------------------------------------------------------------------------------
function pill(el, text, kind) { el.textContent = text; el.className = 'pill' + (kind ? ' ' + kind : ''); }

function updateHealth() {
  if (state.ended) pill($('ws-state'), 'console: session ended', 'warn');
  else pill($('ws-state'), state.wsOpen ? 'console: live' : 'console: reconnecting', state.wsOpen ? 'ok' : 'bad');
  const v = state.values;
  if ('cab/link_ok' in v) pill($('cab-link'), v['cab/link_ok'] ? 'cab link: ok' : 'cab link: LOST', v['cab/link_ok'] ? 'ok' : 'bad');
  else pill($('cab-link'), 'cab link: none (desk driver)', '');
  const stalled = state.ageS > 0.4;
  let sim = 'running', kind = 'ok';
  if (state.ended) { sim = 'ended'; kind = 'warn'; }
  else if (!state.wsOpen) { sim = '—'; kind = ''; }
  else if (v['session/paused']) { sim = 'paused'; kind = 'warn'; }
  else if (stalled && state.pausedRequested) { sim = 'paused'; kind = 'warn'; }
  else if (stalled) { sim = 'no steps for ' + state.ageS.toFixed(1) + ' s'; kind = 'bad'; }
  pill($('sim-state'), 'sim: ' + sim, kind);
  if ('session/estop' in v) pill($('estop-state'), v['session/estop'] ? 'e-stop: ACTIVE' : 'e-stop: off', v['session/estop'] ? 'bad' : 'ok');
  const platform = platformWord(v);
  $('platform-state').hidden = !platform;
  if (platform) pill($('platform-state'), 'platform: ' + platform.word, platform.kind);
  if ('log/enabled' in v) {
    $('btn-log').hidden = false;
    $('btn-log').textContent = 'Logging: ' + (v['log/enabled'] ? 'on' : 'off');
  }
}

// ---- gauges ------------------------------------------------------------------------------
function gauge(canvas, value, max, step) {
  const g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height, cx = w / 2, cy = h * 0.58, r = Math.min(w / 2 - 8, h * 0.5);
  const a0 = Math.PI * 0.8, a1 = Math.PI * 2.2;
  g.clearRect(0, 0, w, h);
  g.lineWidth = 10; g.lineCap = 'round';
  g.strokeStyle = '#2a323c';
  g.beginPath(); g.arc(cx, cy, r, a0, a1); g.stroke();
  const f = Math.max(0, Math.min(1, value / max));
  g.strokeStyle = '#4fb3ff';
  g.beginPath(); g.arc(cx, cy, r, a0, a0 + (a1 - a0) * f); g.stroke();
  g.fillStyle = '#8a96a3'; g.font = '10px sans-serif'; g.textAlign = 'center';
  for (let t = 0; t <= max + 1e-9; t += step) {
    const a = a0 + (a1 - a0) * (t / max);
    g.fillText(String(t), cx + Math.cos(a) * (r - 20), cy + Math.sin(a) * (r - 20) + 3);
  }
}

function drawChart(canvas, series, lo, hi, unit) {
  const g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height;
  g.clearRect(0, 0, w, h);
  g.strokeStyle = '#222a33'; g.lineWidth = 1;
  for (let i = 1; i < 4; ++i) { g.beginPath(); g.moveTo(0, h * i / 4); g.lineTo(w, h * i / 4); g.stroke(); }
  const hist = state.history;
  if (!hist.length) return;
  const tEnd = hist[hist.length - 1].t, tStart = tEnd - CHART_SPAN_S;
  const X = (t) => (t - tStart) / CHART_SPAN_S * w;
  const Y = (v) => h - 4 - (v - lo) / (hi - lo) * (h - 8);
  // The exercise's events at their time: messages blue, penalties red over them (a penalty and
  // its message often come in the same step).
  const marks = state.ex.events.filter((e) => e && e.t >= tStart);
  for (const e of marks.filter((m) => m.kind !== 'penalty').concat(marks.filter((m) => m.kind === 'penalty'))) {
    g.strokeStyle = e.kind === 'penalty' ? '#ff4d4d' : '#4fb3ff'; g.lineWidth = 2;
    const x = Math.round(X(e.t));  // on the pixel grid: a crisp line, not a smear
    g.beginPath(); g.moveTo(x, 0); g.lineTo(x, h); g.stroke();
  }
  for (const s of series) {
    g.strokeStyle = s.colour; g.lineWidth = 1.5; g.beginPath();
    hist.forEach((p, i) => { const x = X(p.t), y = Y(p[s.key]); if (i) g.lineTo(x, y); else g.moveTo(x, y); });
    g.stroke();
  }
  g.fillStyle = '#8a96a3'; g.font = '11px sans-serif'; g.textAlign = 'left';
  g.fillText(series.map((s) => s.label).join('  ') + '  [' + lo + ' … ' + hi + ' ' + unit + ']', 6, 13);
}

// ---- map ---------------------------------------------------------------------------------
// A surface's colour as the session's surface table gives it (content/surfaces.toml map_colour).
function surfaceColour(m, index) {
  return (m.surface_colours && m.surface_colours[index]) || [128, 128, 128];
}

function buildMapImage(m) {
  const cols = m.columns, rows = m.rows, cell = m.cell_m;
  const img = document.createElement('canvas');
  img.width = cols; img.height = rows;
  const g = img.getContext('2d');
  const data = g.createImageData(cols, rows);
  const H = (c, r) => m.heights[Math.min(rows - 1, Math.max(0, r)) * cols + Math.min(cols - 1, Math.max(0, c))] / 100;
  const light = [-0.5, 0.5, 0.7071];
  for (let r = 0; r < rows; ++r) {
    for (let c = 0; c < cols; ++c) {
      const dx = (H(c + 1, r) - H(c - 1, r)) / (2 * cell), dy = (H(c, r + 1) - H(c, r - 1)) / (2 * cell);
      const n = Math.hypot(dx, dy, 1);
      const shade = 0.6 + 0.5 * ((-dx * light[0] - dy * light[1] + light[2]) / n - light[2]);
      const col = surfaceColour(m, m.surfaces[r * cols + c]);
      const o = ((rows - 1 - r) * cols + c) * 4;  // row 0 is south: the image's last row
      data.data[o] = Math.min(255, col[0] * shade); data.data[o + 1] = Math.min(255, col[1] * shade);
      data.data[o + 2] = Math.min(255, col[2] * shade); data.data[o + 3] = 255;
    }
  }
  g.putImageData(data, 0, 0);
  return img;
}

// Paints the terrain, a track, marks, the classroom's other cabs and the vehicle on a canvas.
// view: {pose {x, y, yaw}, track [[x, y]], marks [{x, y, colour}], others [{id, x, y, yaw,
// stale}], follow}.
function paintMap(canvas, view) {
  const g = canvas.getContext('2d'), size = canvas.width;
  g.fillStyle = '#0b0e11'; g.fillRect(0, 0, size, size);
  const m = view.map || state.map, pose = view.pose;  // a review draws its recording's own terrain
  let cx = 0, cy = 0, span = 200;
  if (m) {
    const w = m.columns * m.cell_m, h = m.rows * m.cell_m;
    cx = m.origin_x - m.cell_m / 2 + w / 2; cy = m.origin_y - m.cell_m / 2 + h / 2; span = Math.max(w, h);
  }
  if (view.follow && pose) { cx = pose.x; cy = pose.y; span = 120; }
  const P = (x, y) => [(x - cx) / span * size + size / 2, size / 2 - (y - cy) / span * size];
  const mapImage = view.map ? view.mapImage : state.mapImage;
  if (m && mapImage) {
    const [x0, y0] = P(m.origin_x - m.cell_m / 2, m.origin_y - m.cell_m / 2 + m.rows * m.cell_m);
    g.imageSmoothingEnabled = span < 150 ? false : true;
    g.drawImage(mapImage, x0, y0, m.columns * m.cell_m / span * size, m.rows * m.cell_m / span * size);
  }
  const track = view.track || [];
  if (track.length > 1) {
    g.strokeStyle = 'rgba(255, 230, 90, 0.9)'; g.lineWidth = 2; g.beginPath();
    track.forEach((p, i) => { const [x, y] = P(p[0], p[1]); if (i) g.lineTo(x, y); else g.moveTo(x, y); });
    g.stroke();
  }
  for (const mk of view.marks || []) {
    const [x, y] = P(mk.x, mk.y);
    g.fillStyle = mk.colour; g.strokeStyle = '#000'; g.lineWidth = 1;
    g.beginPath(); g.arc(x, y, 4, 0, Math.PI * 2); g.fill(); g.stroke();
  }
  for (const o of view.others || []) {  // the classroom's other cabs: blue, grey while stale
    const [x, y] = P(o.x, o.y);
    const s = Math.max(6, 5 / span * size);
    g.save(); g.translate(x, y); g.rotate(-(o.yaw || 0));
    g.fillStyle = o.stale ? '#8a94a0' : '#4da3ff'; g.strokeStyle = '#fff'; g.lineWidth = 1;
    g.beginPath(); g.moveTo(s * 1.4, 0); g.lineTo(-s, s * 0.8); g.lineTo(-s * 0.5, 0); g.lineTo(-s, -s * 0.8); g.closePath();
    g.fill(); g.stroke(); g.restore();
    g.fillStyle = '#d8dee6'; g.font = '11px sans-serif'; g.fillText(o.id, x + s + 3, y - s);
  }
  if (pose) {
    const [x, y] = P(pose.x, pose.y);
    const s = Math.max(7, 5 / span * size);
    g.save(); g.translate(x, y); g.rotate(-(pose.yaw || 0));
    g.fillStyle = '#ff4d4d'; g.strokeStyle = '#fff'; g.lineWidth = 1.5;
    g.beginPath(); g.moveTo(s * 1.4, 0); g.lineTo(-s, s * 0.8); g.lineTo(-s * 0.5, 0); g.lineTo(-s, -s * 0.8); g.closePath();
    g.fill(); g.stroke(); g.restore();
  }
  g.fillStyle = '#d8dee6'; g.font = '11px sans-serif';
  g.fillText('N ↑   ' + span.toFixed(0) + ' m across' + (pose ? '   x ' + fmt(pose.x, 1) + '  y ' + fmt(pose.y, 1) : ''), 8, size - 8);
}

function drawMap() {
  const v = state.values;
  const pose = v['vehicle/x'] === undefined ? null : { x: v['vehicle/x'], y: v['vehicle/y'], yaw: v['vehicle/yaw'] };
  const marks = state.ex.events.filter((e) => e && e.kind === 'penalty').map((e) => ({ x: e.x, y: e.y, colour: '#ff4d4d' }));
  paintMap($('map'), { pose, track: state.track, marks, others: otherCabs(v), follow: $('map-follow').checked });
}

// The classroom's other cabs in this cab's world, from their signals (peer/ID/x, y, yaw,
// in_world, stale): none outside a classroom.
function otherCabs(v) {
  const out = [];
  for (const name of Object.keys(v)) {
    const m = /^peer\/([A-Za-z0-9_-]+)\/x$/.exec(name);
    if (!m || v['peer/' + m[1] + '/in_world'] !== 1) continue;
    const p = 'peer/' + m[1] + '/';
    out.push({ id: m[1], x: v[p + 'x'], y: v[p + 'y'], yaw: v[p + 'yaw'], stale: v[p + 'stale'] === 1 });
  }
  return out;
}

function loadMap() {
  api('/api/map').then((m) => {
    state.map = m;
    state.surfaceNames = m.surface_names;
    state.mapImage = buildMapImage(m);
    const legend = $('map-legend');
    legend.innerHTML = '';
    const seen = new Set(m.surfaces);
    m.surface_names.forEach((n, i) => {
      if (!seen.has(i)) return;
      const c = surfaceColour(m, i), span = document.createElement('span'), sw = document.createElement('i');
      sw.style.background = 'rgb(' + c.join(',') + ')';
      span.appendChild(sw); span.appendChild(document.createTextNode(n));
      legend.appendChild(span);
    });
    drawMap();
  }).catch(() => { $('map-legend').textContent = 'no terrain map in this session'; });
  api('/api/track').then((t) => { if (t.points.length > state.track.length) state.track = t.points; }).catch(() => {});
}

// ---- forms and tables ----------------------------------------------------------------------
function rangeText(s) {
  const lo = s.min === null ? '−∞' : s.min, hi = s.max === null ? '∞' : s.max;
  return '[' + lo + ', ' + hi + ']' + (s.unit ? ' ' + s.unit : '');
}

function buildSetForm() {
  const sel = $('set-signal'), keep = sel.value;
  sel.innerHTML = '';
  for (const s of state.catalog.filter((s) => s.writable)) {
    const o = document.createElement('option');
    o.value = s.name; o.textContent = s.name;
    sel.appendChild(o);
  }
  if (keep && state.byName[keep]) sel.value = keep;
  updateSetInfo();
}

function updateSetInfo() {
  const s = state.byName[$('set-signal').value];
  if (!s) { $('set-info').textContent = 'no writable signals'; return; }
  const input = $('set-value');
  input.min = s.min === null ? '' : s.min; input.max = s.max === null ? '' : s.max;
  input.step = s.kind === 'real' ? 'any' : '1';
  $('set-info').textContent = s.kind + ' ' + rangeText(s) + ', now ' + fmt(state.values[s.name], 4) +
    (s.description ? ' — ' + s.description : '');
}

function buildFriction() {
  const box = $('friction');
  box.innerHTML = '';
  const list = state.catalog.filter((s) => /^surface\/[^/]+\/mu_scale$/.test(s.name));
  if (!list.length) { box.textContent = 'no surface friction signals'; return; }
  for (const s of list) {
    const row = document.createElement('div'); row.className = 'row';
    const label = document.createElement('span'); label.textContent = s.name.split('/')[1];
    const range = document.createElement('input');
    range.type = 'range'; range.min = s.min ?? 0; range.max = s.max ?? 2; range.step = 0.05;
    range.value = state.values[s.name] ?? 1; range.dataset.signal = s.name;
    const out = document.createElement('span'); out.textContent = fmt(state.values[s.name], 2);
    range.oninput = () => { out.textContent = Number(range.value).toFixed(2); };
    range.onchange = () => send({ cmd: 'set', signal: s.name, value: Number(range.value) });
    row.append(label, range, out);
    box.appendChild(row);
  }
}

function buildSignalTable() {
  const body = $('signals').tBodies[0];
  body.innerHTML = '';
  for (const s of state.catalog) {
    const tr = document.createElement('tr');
    tr.dataset.name = s.name;
    if (s.writable) tr.className = 'writable';
    tr.title = (s.description || '') + ' ' + rangeText(s) + (s.writable ? ' (writable)' : '');
    const a = document.createElement('td'), b = document.createElement('td'), c = document.createElement('td');
    a.textContent = s.name; c.textContent = s.unit;
    tr.append(a, b, c);
    body.appendChild(tr);
  }
  applyFilter();
}

function applyFilter() {
  const f = $('filter').value.trim().toLowerCase();
  for (const tr of $('signals').tBodies[0].rows) tr.hidden = f !== '' && !tr.dataset.name.includes(f);
}

function wheelName(i) {
  const axle = Math.floor(i / 2), side = i % 2 ? 'R' : 'L';
  return axle === 0 ? 'front ' + side : 'axle ' + (axle + 1) + ' ' + side;
}

function wheelCount() {
  let n = 0;
  while (state.byName['wheel/' + n + '/slip']) ++n;
  return n;
}

function buildWheels() {
  const body = $('wheels').tBodies[0];
  body.innerHTML = '';
  for (let i = 0; i < wheelCount(); ++i) {
    const tr = document.createElement('tr');
    for (let k = 0; k < 6; ++k) tr.appendChild(document.createElement('td'));
    tr.cells[0].textContent = i + ' ' + wheelName(i);
    body.appendChild(tr);
  }
}

function renderWheels() {
  const rows = $('wheels').tBodies[0].rows, v = state.values;
  for (let i = 0; i < rows.length; ++i) {
    const w = 'wheel/' + i + '/';
    const slip = v[w + 'slip'] || 0;
    rows[i].cells[1].innerHTML = '<span class="slip" style="width:' + Math.min(60, Math.abs(slip) * 60).toFixed(0) + 'px"></span>' + fmt(slip, 3);
    rows[i].cells[2].textContent = fmt((v[w + 'slip_angle'] || 0) * 180 / Math.PI, 1);
    rows[i].cells[3].textContent = fmt((v[w + 'sinkage'] || 0) * 1000, 1);
    rows[i].cells[4].textContent = fmt((v[w + 'fz'] || 0) / 1000, 2);
    const si = v[w + 'surface'];
    rows[i].cells[5].textContent = si === undefined ? '—' : (state.surfaceNames[si] || String(si));
  }
}

// The platform's state (motion/state, the motion room's numbering) as a word; null without a
// platform in the session.
const PLATFORM_WORDS = [['parked', ''], ['engaging', 'warn'], ['running', 'ok'], ['parking', 'warn'], ['e-stop', 'bad'], ['fault', 'bad']];
function platformWord(v) {
  if (!('motion/state' in v)) return null;
  const w = PLATFORM_WORDS[v['motion/state']];
  return w ? { word: w[0], kind: w[1] } : { word: 'state ' + v['motion/state'], kind: 'bad' };
}

function renderPlatform() {
  const v = state.values;
  if (!('motion/x' in v)) return;
  const box = $('platform');
  const deg = (k) => fmt((v['motion/' + k] || 0) * 180 / Math.PI, 2);
  const mm = (k) => fmt((v['motion/' + k] || 0) * 1000, 0);
  let html = '<div>pose: x ' + mm('x') + ' mm, y ' + mm('y') + ' mm, z ' + mm('z') + ' mm; roll ' + deg('roll') +
    '°, pitch ' + deg('pitch') + '°, yaw ' + deg('yaw') + '°</div>';
  const platform = platformWord(v);
  if (platform) html = '<div class="platform-word">platform: <b id="platform-word">' + platform.word + '</b></div>' + html;
  for (let i = 0; 'motion/actuator/' + i + '/length' in v; ++i) {
    const name = 'motion/actuator/' + i + '/length', s = state.byName[name], len = v[name];
    let f = null;
    if (s && s.min !== null && s.max !== null && s.max > s.min) f = (len - s.min) / (s.max - s.min);
    html += '<div class="act"><span>' + (i + 1) + '</span><div class="track">' +
      (f === null ? '' : '<i style="left:calc(' + (Math.max(0, Math.min(1, f)) * 100).toFixed(1) + '% - 2px)"></i>') +
      '</div><span>' + fmt(len, 3) + ' m</span></div>';
  }
  box.innerHTML = html;
  box.className = '';
}

// ---- one frame ---------------------------------------------------------------------------
function render() {
  const v = state.values;
  const kmh = (v['vehicle/speed'] || 0) * 3.6, rpm = v['engine/rpm'] || 0;
  $('sim-time').textContent = fmt(state.time, 2);
  $('speed-readout').textContent = fmt(kmh, 1);
  $('rpm-readout').textContent = fmt(rpm, 0);
  const gear = v['driveline/gear'];
  $('gear-readout').textContent = gear === undefined ? '—' : gear < 0 ? 'R' : gear === 0 ? 'N' : String(gear);
  state.rpmMax = Math.max(state.rpmMax, Math.ceil(rpm / 1000) * 1000);
  gauge($('g-speed'), Math.abs(kmh), 120, 20);
  gauge($('g-rpm'), rpm, state.rpmMax, state.rpmMax > 4000 ? 1000 : 500);
  const pct = (k) => (Math.max(0, Math.min(1, v[k] || 0)) * 100).toFixed(1) + '%';
  $('bar-throttle').style.width = pct('input/throttle');
  $('bar-brake').style.width = pct('input/brake');
  $('bar-clutch').style.width = pct('input/clutch');
  // + steers left: the mark moves left.
  $('steer-mark').style.left = (50 - Math.max(-1, Math.min(1, v['input/steer'] || 0)) * 50).toFixed(1) + '%';
  drawChart($('chart-speed'), [{ key: 'speed', colour: '#4fb3ff', label: 'speed km/h' }], 0, 120, 'km/h');
  drawChart($('chart-rpm'), [{ key: 'rpm', colour: '#f0b43c', label: 'engine rpm' }], 0, state.rpmMax, 'rpm');
  drawChart($('chart-pedals'), [{ key: 'thr', colour: '#3ecf6e', label: 'throttle' }, { key: 'brk', colour: '#ff4d4d', label: 'brake' },
    { key: 'clu', colour: '#4fb3ff', label: 'clutch' }, { key: 'steer', colour: '#f0b43c', label: 'steer' }], -1, 1, '');
  drawMap();
  renderWheels();
  renderPlatform();
  renderPanels();
  renderExercise();
  updateHealth();
  for (const r of document.querySelectorAll('#friction input[type=range]')) {
    if (document.activeElement !== r && r.dataset.signal in v) {
      r.value = v[r.dataset.signal];
      r.nextSibling.textContent = fmt(v[r.dataset.signal], 2);
    }
  }
  const now = performance.now();
  if (now - state.lastTableUpdate > 200) {
    state.lastTableUpdate = now;
    for (const tr of $('signals').tBodies[0].rows) if (!tr.hidden) tr.cells[1].textContent = fmt(v[tr.dataset.name], 4);
    if (document.activeElement !== $('set-value')) updateSetInfo();
  }
}

// ---- session and scenario choice -----------------------------------------------------------
function loadSession() {
  api('/api/session').then((info) => {
    state.session = info;
    $('trainee').textContent = info.trainee ? 'trainee: ' + info.trainee : '';
    $('trainee').hidden = !info.trainee;
    $('scenario-current').textContent = 'running: ' + (info.exercise ? 'exercise ' + info.exercise.title + ' on ' : '') +
      info.title + ' (' + info.scenario + ', ' + info.vehicle + ')';
    selectRunning();
    showExerciseCard();
    loadExerciseEvents();
  }).catch(() => { $('scenario-current').textContent = ''; });
}

// The choice that runs now: the exercise when one scores the session, else the scenario.
function selectRunning() {
  const info = state.session, sel = $('scenario-select');
  if (!info) return;
  const want = info.exercise ? 'exercise:' + info.exercise.name : 'scenario:' + info.scenario;
  if ([...sel.options].some((o) => o.value === want)) sel.value = want;
}

// ---- the exercise, live ------------------------------------------------------------------------
function showExerciseCard() {
  const ex = state.session && state.session.exercise;
  $('ex-none').hidden = !!ex;
  $('ex-body').hidden = !ex;
  $('ex-title').textContent = ex ? ex.title : '—';
  if (ex) $('ex-of').textContent = 'of ' + fmt(ex.start_score, 0) + ', pass mark ' + fmt(ex.pass_mark, 0);
  renderExercise();
}

// The session's events so far (after a reload of the page or a new session), then the live ones.
function loadExerciseEvents() {
  api('/api/exercise').then((r) => {
    if (r.session < state.ex.session) return;
    if (r.session !== state.ex.session) state.ex = { session: r.session, events: [] };
    r.events.forEach((e, n) => { state.ex.events[n] = e; });
    renderExercise();
  }).catch((e) => message(e.message, 'error'));
}

function onExerciseEvent(session, n, e) {
  if (session < state.ex.session) return;  // the last session's, late
  if (session !== state.ex.session) state.ex = { session, events: [] };
  if (state.ex.events[n]) return;
  state.ex.events[n] = e;
  if (e.kind === 'penalty') message('exercise: penalty ' + fmt(e.penalty, 0) + ' at t = ' + fmt(e.t, 1) + ' s: ' + e.what, 'error');
  renderExercise();
}

function renderExercise() {
  const ex = state.session && state.session.exercise;
  const v = state.values;
  $('ex-score').textContent = 'exercise/score' in v ? fmt(v['exercise/score'], 0) : '—';
  const events = state.ex.events.filter((e) => e);
  const penalties = events.filter((e) => e.kind === 'penalty'), messages = events.filter((e) => e.kind === 'message');
  $('ex-count').textContent = penalties.length ? '(' + penalties.length + ', −' + fmt(penalties.reduce((a, e) => a + e.penalty, 0), 0) + ')' : '';
  const verdict = $('ex-verdict');
  if (ex && 'exercise/score' in v) {
    const above = v['exercise/score'] >= ex.pass_mark;
    verdict.textContent = above ? 'above the pass mark' : 'below the pass mark';
    verdict.className = 'pill ' + (above ? 'ok' : 'bad');
  } else { verdict.textContent = ''; verdict.className = 'pill'; }
  const list = (ul, items, text) => {
    const key = state.ex.session + ':' + items.length;
    if (ul.dataset.key === key) return;  // nothing new
    ul.dataset.key = key;
    ul.innerHTML = '';
    for (const e of items.slice().reverse()) {  // the newest first
      const li = document.createElement('li'), b = document.createElement('b');
      b.textContent = 't = ' + fmt(e.t, 1) + ' s';
      li.append(b, document.createTextNode(text(e)));
      ul.appendChild(li);
    }
    if (!items.length) ul.innerHTML = '<li class="hint">none yet</li>';
  };
  list($('ex-penalties'), penalties, (e) => '−' + fmt(e.penalty, 0) + ' ' + e.what + ' (score ' + fmt(e.score, 0) + ')');
  list($('ex-messages'), messages, (e) => e.text);
}

// ---- an ended session: the server's last word before it closes ---------------------------------
function onEnded(m) {
  state.ended = m;
  document.body.classList.add('session-ended');
  const box = $('ended');
  box.hidden = false;
  box.textContent = 'Session ended' + (m.why ? ': ' + m.why : '') + (m.time_s === null || m.time_s === undefined ? '' : ' at t = ' + fmt(m.time_s, 1) + ' s') +
    '. The values below are its last; start cabsim again for a new session.';
  for (const el of document.querySelectorAll('button, input, select, textarea')) el.disabled = true;
  updateHealth();
}

function loadScenarios() {
  api('/api/scenarios').then((r) => {
    const sel = $('scenario-select');
    sel.innerHTML = '';
    // Exercises first (scored: the exercise's events and penalties), then the scenarios alone.
    const group = (label, kind, list, text) => {
      if (!list || !list.length) return;
      const g = document.createElement('optgroup');
      g.label = label;
      for (const it of list) {
        const o = document.createElement('option');
        o.value = kind + ':' + it.name; o.dataset.kind = kind; o.dataset.name = it.name;
        o.textContent = it.error ? it.name + ' (does not load)' : text(it);
        o.disabled = !!it.error; o.title = it.error || it.file;
        g.appendChild(o);
      }
      sel.appendChild(g);
    };
    if (r.exercises_available) group('Exercises (scored)', 'exercise', r.exercises, (e) => e.title + ' — exercise ' + e.name + ' on ' + e.scenario);
    group('Scenarios (free driving, not scored)', 'scenario', r.scenarios, (sc) => sc.name + ' — ' + sc.title);
    selectRunning();
    sel.disabled = $('btn-scenario').disabled = state.ended || !r.available || !sel.options.length;
    if (!r.available) $('btn-scenario').title = 'choosing a scenario is not available in this session';
  }).catch((e) => message(e.message, 'error'));
}

// ---- conditions and faults: built from the writable signals ---------------------------------
function signalRow(s, box) {
  const row = document.createElement('div'); row.className = 'row';
  const label = document.createElement('span'); label.textContent = s.name.replace(/^(fault|weather)\//, '');
  label.title = s.name + ' ' + rangeText(s) + (s.description ? ' — ' + s.description : '');
  row.appendChild(label);
  const out = document.createElement('span'); out.className = 'now'; out.dataset.signal = s.name;
  if (s.kind === 'boolean') {
    const b = document.createElement('button');
    b.className = 'fault-btn'; b.dataset.signal = s.name; b.type = 'button';
    b.textContent = 'off';
    b.onclick = () => send({ cmd: 'set', signal: s.name, value: state.values[s.name] ? 0 : 1 });
    row.appendChild(b);
  } else {
    const wrap = document.createElement('span');
    const input = document.createElement('input');
    input.type = 'number'; input.step = s.kind === 'real' ? 'any' : '1'; input.dataset.signal = s.name;
    if (s.min !== null) input.min = s.min;
    if (s.max !== null) input.max = s.max;
    input.value = state.values[s.name] ?? '';
    const b = document.createElement('button'); b.type = 'button'; b.className = 'small'; b.textContent = 'Set';
    b.onclick = () => send({ cmd: 'set', signal: s.name, value: Number(input.value) });
    wrap.append(input, ' ', b);
    row.appendChild(wrap);
  }
  row.appendChild(out);
  box.appendChild(row);
}

function buildSignalPanel(box, test, none) {
  box.innerHTML = '';
  const list = state.catalog.filter((s) => s.writable && test(s.name));
  if (!list.length) { box.innerHTML = '<span class="hint">' + none + '</span>'; return; }
  for (const s of list) signalRow(s, box);
}

function buildConditions() {
  buildSignalPanel($('conditions'), (n) => /^(weather|environment|light)\//.test(n),
    'no weather or light signals in this session');
}

function buildFaults() {
  buildSignalPanel($('faults'), (n) => n.startsWith('fault/'), 'no fault signals in this session');
}

function renderPanels() {
  const v = state.values;
  for (const b of document.querySelectorAll('button.fault-btn')) {
    const on = !!v[b.dataset.signal];
    b.textContent = on ? 'ON' : 'off';
    b.classList.toggle('on', on);
  }
  for (const o of document.querySelectorAll('#faults .now, #conditions .now')) o.textContent = fmt(v[o.dataset.signal], 2);
}

// ---- window thumbnails -----------------------------------------------------------------------
function loadThumbnails() {
  const box = $('thumbs');
  if (!state.hello.thumbnails) {
    box.innerHTML = '<span class="hint">this session does not render the windows (start cabsim with --frames DIR to see them here)</span>';
    return;
  }
  api('/api/thumbnails').then((r) => {
    box.innerHTML = '';
    r.channels.forEach((name, i) => {
      const fig = document.createElement('figure'), img = document.createElement('img'), cap = document.createElement('figcaption');
      img.alt = name; cap.textContent = name;
      fig.append(img, cap); box.appendChild(fig);
      state.thumbs.push({ i, img, cap, name, busy: false });
    });
    setInterval(refreshThumbnails, 333);  // three a second
  }).catch((e) => message(e.message, 'error'));
}

function refreshThumbnails() {
  if (document.hidden) return;
  for (const t of state.thumbs) {
    if (t.busy) continue;
    t.busy = true;
    fetch('/api/thumbnail/' + t.i + '.png', { headers: { Authorization: 'Bearer ' + TOKEN }, cache: 'no-store' })
      .then((r) => (r.ok ? r.blob() : null))
      .then((b) => {
        if (b) {
          const old = t.img.src;
          t.img.src = URL.createObjectURL(b);
          if (old.startsWith('blob:')) URL.revokeObjectURL(old);
          t.cap.textContent = t.name;
        } else t.cap.textContent = t.name + ': no image yet';
      }).catch(() => {}).finally(() => { t.busy = false; });
  }
}

// ---- tuning forms: the TOML text, and a field for each number in it ---------------------------
const NUMBER_LINE = /^(\s*)([A-Za-z0-9_]+)(\s*=\s*)(-?(?:\d[\d_]*)(?:\.\d+)?(?:[eE][+-]?\d+)?|true|false)(\s*(?:#.*)?)$/;

function loadConfigs() {
  if (!state.hello.configs) return;
  api('/api/configs').then((list) => {
    const sel = $('config-select');
    sel.innerHTML = '';
    for (const c of list) { const o = document.createElement('option'); o.value = c.name; o.textContent = c.name; sel.appendChild(o); }
    $('config-none').hidden = list.length > 0;
    $('config-body').hidden = list.length === 0;
    if (list.length) loadConfig(sel.value);
  }).catch((e) => message(e.message, 'error'));
}

function loadConfig(name) {
  api('/api/configs/' + encodeURIComponent(name)).then((c) => {
    $('config-file').textContent = c.file + ' — edits are checked by the file\'s own loader, written to the file and applied live (recorded)';
    $('config-text').value = c.text;
    $('config-status').textContent = ''; $('config-status').className = 'hint';
    buildConfigFields();
  }).catch((e) => message(e.message, 'error'));
}

function buildConfigFields() {
  const box = $('config-fields');
  box.innerHTML = '';
  const lines = $('config-text').value.split('\n');
  let section = '', counts = {};
  lines.forEach((line, i) => {
    const h = line.match(/^\s*(\[\[?)\s*([A-Za-z0-9_.]+)\s*\]\]?/);
    if (h) {
      section = h[2];
      if (h[1] === '[[') { counts[section] = (counts[section] || 0) + 1; section += ' ' + counts[section]; }
      const d = document.createElement('div'); d.className = 'sec'; d.textContent = section; box.appendChild(d);
      return;
    }
    const m = line.match(NUMBER_LINE);
    if (!m) return;
    const label = document.createElement('label'), input = document.createElement('input');
    label.textContent = m[2];
    input.value = m[4]; input.dataset.line = i; input.title = 'line ' + (i + 1);
    input.onchange = () => {
      const all = $('config-text').value.split('\n');
      const cur = all[i].match(NUMBER_LINE);
      if (!cur) { buildConfigFields(); return; }
      all[i] = cur[1] + cur[2] + cur[3] + input.value.trim() + cur[5];
      $('config-text').value = all.join('\n');
    };
    label.appendChild(input);
    box.appendChild(label);
  });
}

function applyConfig() {
  const name = $('config-select').value, status = $('config-status');
  status.textContent = 'checking…'; status.className = 'hint';
  send({ cmd: 'config', name, text: $('config-text').value }, (r) => {
    if (r.type === 'ack') {
      status.textContent = 'applied at t = ' + fmt(state.time, 2) + ' s (' + r.file + ')'; status.className = 'ok';
      return;
    }
    status.textContent = r.error; status.className = 'error';
    if (r.line) {  // put the caret on the line the loader names
      const ta = $('config-text'), lines = ta.value.split('\n');
      let at = 0;
      for (let k = 0; k < r.line - 1 && k < lines.length; ++k) at += lines[k].length + 1;
      ta.focus(); ta.setSelectionRange(at, at + (lines[r.line - 1] || '').length);
    }
  });
}

// ---- review of recordings ---------------------------------------------------------------------
const EVENT_COLOURS = { off_road: '#c98b2e', collision: '#ff4d4d', speeding: '#f0e040', stall: '#c070ff', estop: '#ff2a6d', scoring: '#4fb3ff',
  fault: '#ff8c1a', action: '#9ad0a0' };

function loadRecordings() {
  api('/api/recordings').then((r) => {
    $('rec-dir').textContent = r.dir ? 'in ' + r.dir : 'this session has no recordings folder';
    const ul = $('rec-list');
    ul.innerHTML = '';
    for (const rec of r.recordings) {
      const li = document.createElement('li'), b = document.createElement('button');
      b.dataset.name = rec.name;
      b.textContent = rec.name + '  ·  ' + (rec.bytes / 1024).toFixed(0) + ' KiB  ·  ' + new Date(rec.modified_unix_s * 1000).toLocaleString();
      b.onclick = () => openReview(rec.name);
      if (state.review && state.review.name === rec.name) b.className = 'active';
      li.appendChild(b); ul.appendChild(li);
    }
    if (!r.recordings.length) ul.innerHTML = '<li class="hint">no recordings yet</li>';
  }).catch((e) => message(e.message, 'error'));
}

function openReview(name, limitKmh) {
  reviewPause();
  state.review = { name, data: null, t: 0, playing: false };
  for (const b of document.querySelectorAll('#rec-list button')) b.className = b.dataset.name === name ? 'active' : '';
  $('review-state').textContent = 'replaying ' + name + '…';
  const q = limitKmh ? '?speed_limit_kmh=' + encodeURIComponent(limitKmh) : '';
  const poll = () => {
    if (!state.review || state.review.name !== name) return;
    fetch('/api/recordings/' + encodeURIComponent(name) + '/review' + q, { headers: { Authorization: 'Bearer ' + TOKEN }, cache: 'no-store' })
      .then((r) => r.json().then((j) => ({ status: r.status, j })))
      .then(({ status, j }) => {
        if (status === 202) {
          $('review-state').textContent = 'replaying ' + name + '… ' + (100 * (j.progress || 0)).toFixed(0) + ' %';
          setTimeout(poll, 300);
        } else if (status === 200) showReview(j);
        else $('review-state').textContent = name + ': ' + (j.error || 'HTTP ' + status);
      }).catch((e) => { $('review-state').textContent = name + ': ' + e.message; });
  };
  poll();
}

function showReview(data) {
  const rv = state.review;
  rv.data = data;
  rv.col = {};
  data.columns.forEach((c, i) => { rv.col[c] = i; });
  rv.track = data.samples.map((s) => [s[rv.col.x], s[rv.col.y]]);
  rv.map = data.map || null;
  rv.mapImage = data.map ? buildMapImage(data.map) : null;
  const n = data.events.length;
  $('review-state').textContent = 'ready: ' + data.name + ', ' + fmt(data.duration_s, 1) + ' s, ' + n + ' event' + (n === 1 ? '' : 's') +
    (data.complete ? '' : ' (incomplete recording: ' + data.damage + ')') + (data.stale ? ' (the file has grown: reopen for the rest)' : '');
  const ex = data.exercise;
  $('review-title').textContent = data.scenario + ' — ' + data.vehicle + (ex ? ' — ' + ex.title + ': score ' + fmt(ex.score, 0) +
    ' of ' + fmt(ex.start_score, 0) + ' (pass mark ' + fmt(ex.pass_mark, 0) + '), ' + (ex.passed ? 'passed' : 'not passed') +
    ', ' + ex.penalties + ' penalt' + (ex.penalties === 1 ? 'y' : 'ies') : '');
  $('review-body').hidden = false;
  const scrub = $('review-scrub');
  scrub.max = data.duration_s; scrub.value = 0;
  $('review-limit').value = Math.round(data.speed_limit_used_mps * 3.6);
  const ul = $('review-events');
  ul.innerHTML = '';
  for (const e of data.events) {
    const li = document.createElement('li'), sw = document.createElement('i');
    sw.style.background = EVENT_COLOURS[e.kind] || '#ccc';
    li.dataset.kind = e.kind;
    const span = e.t_end > e.t_start ? ' (' + fmt(e.t_end - e.t_start, 1) + ' s)' : '';
    li.append(sw, document.createTextNode(fmt(e.t_start, 1) + ' s  ' + e.kind.replace('_', '-') + span + (e.what ? ': ' + e.what : '')));
    li.onclick = () => reviewSeek(e.t_start);
    ul.appendChild(li);
  }
  if (!n) ul.innerHTML = '<li class="hint">no events</li>';
  reviewSeek(0);
}

function reviewSample(t) {
  const s = state.review.data.samples;
  let lo = 0, hi = s.length - 1;
  while (lo < hi) { const mid = (lo + hi + 1) >> 1; if (s[mid][0] <= t + 1e-9) lo = mid; else hi = mid - 1; }
  return s[lo];
}

function reviewSeek(t) {
  const rv = state.review;
  if (!rv || !rv.data || !rv.data.samples.length) return;
  rv.t = Math.max(0, Math.min(rv.data.duration_s, t));
  $('review-scrub').value = rv.t;
  const s = reviewSample(rv.t), c = rv.col;
  $('review-time').textContent = fmt(rv.t, 1);
  $('review-speed').textContent = fmt(s[c.speed] * 3.6, 1);
  $('review-rpm').textContent = fmt(s[c.rpm], 0);
  const gear = s[c.gear];
  $('review-gear').textContent = gear < 0 ? 'R' : gear === 0 ? 'N' : String(gear);
  $('review-pedals').textContent = fmt(s[c.throttle] * 100, 0) + ' % / ' + fmt(s[c.brake] * 100, 0) + ' %';
  $('review-steer').textContent = fmt(s[c.steer], 2);
  $('review-pos').textContent = 'x ' + fmt(s[c.x], 1) + '  y ' + fmt(s[c.y], 1);
  const upto = rv.track.slice(0, rv.data.samples.indexOf(s) + 1);
  paintMap($('review-map'), {
    map: rv.map, mapImage: rv.mapImage,
    pose: { x: s[c.x], y: s[c.y], yaw: s[c.yaw] }, track: upto,
    marks: rv.data.events.map((e) => ({ x: e.x, y: e.y, colour: EVENT_COLOURS[e.kind] || '#ccc' })),
  });
  drawTimeline();
}

function drawTimeline() {
  const rv = state.review, canvas = $('timeline'), g = canvas.getContext('2d');
  const w = canvas.width, h = canvas.height, d = rv.data, T = Math.max(d.duration_s, 1e-6);
  const X = (t) => t / T * w;
  g.clearRect(0, 0, w, h);
  for (const e of d.events) {  // events: spans for intervals, a line for a moment
    g.fillStyle = EVENT_COLOURS[e.kind] || '#ccc';
    g.globalAlpha = 0.75;
    const x0 = X(e.t_start), x1 = Math.max(x0 + 3, X(e.t_end));
    g.fillRect(x0, 0, x1 - x0, 14);
  }
  g.globalAlpha = 1;
  let vmax = 1;
  for (const s of d.samples) vmax = Math.max(vmax, Math.abs(s[rv.col.speed]));
  g.strokeStyle = '#4fb3ff'; g.lineWidth = 1.2; g.beginPath();
  d.samples.forEach((s, i) => { const x = X(s[0]), y = h - 3 - Math.abs(s[rv.col.speed]) / vmax * (h - 22); if (i) g.lineTo(x, y); else g.moveTo(x, y); });
  g.stroke();
  g.strokeStyle = '#fff'; g.lineWidth = 2;
  g.beginPath(); g.moveTo(X(rv.t), 0); g.lineTo(X(rv.t), h); g.stroke();
  g.fillStyle = '#8a96a3'; g.font = '11px sans-serif';
  g.fillText('speed, max ' + fmt(vmax * 3.6, 0) + ' km/h', 6, h - 6);
}

function reviewPlay() {
  const rv = state.review;
  if (!rv || !rv.data || rv.playing) return;
  if (rv.t >= rv.data.duration_s - 1e-6) rv.t = 0;
  rv.playing = true;
  let last = performance.now();
  const tick = (now) => {
    if (!rv.playing || state.review !== rv) return;
    const rate = Number($('review-rate').value) || 1;
    reviewSeek(rv.t + (now - last) / 1000 * rate);
    last = now;
    if (rv.t >= rv.data.duration_s - 1e-6) { rv.playing = false; return; }
    requestAnimationFrame(tick);
  };
  requestAnimationFrame(tick);
}

function reviewPause() { if (state.review) state.review.playing = false; }

// ---- wiring ------------------------------------------------------------------------------
$('btn-pause').onclick = () => send({ cmd: 'pause' });
$('btn-resume').onclick = () => send({ cmd: 'resume' });
$('btn-reset').onclick = () => send({ cmd: 'reset' });
$('btn-estop').onclick = () => send({ cmd: 'estop' });
$('btn-engage').onclick = () => send({ cmd: 'engage' });
$('btn-log').onclick = () => send({ cmd: 'set', signal: 'log/enabled', value: state.values['log/enabled'] ? 0 : 1 });
$('btn-stop').onclick = () => { if (confirm('End the session?')) send({ cmd: 'stop' }); };
$('set-signal').onchange = updateSetInfo;
$('btn-scenario').onclick = () => {
  const o = $('scenario-select').selectedOptions[0];
  if (!o) return;
  const kind = o.dataset.kind, name = o.dataset.name;
  send({ cmd: kind, name }, (r) => { if (r.type === 'ack') message('starting ' + kind + ' ' + name); });
};
$('rec-refresh').onclick = loadRecordings;
$('review-play').onclick = reviewPlay;
$('review-pause').onclick = reviewPause;
$('review-scrub').oninput = () => { reviewPause(); reviewSeek(Number($('review-scrub').value)); };
$('timeline').onclick = (e) => {
  const rv = state.review;
  if (!rv || !rv.data) return;
  const r = $('timeline').getBoundingClientRect();
  reviewPause();
  reviewSeek((e.clientX - r.left) / r.width * rv.data.duration_s);
};
$('review-limit-form').onsubmit = (e) => {
  e.preventDefault();
  if (state.review) openReview(state.review.name, Number($('review-limit').value));
};
$('config-select').onchange = () => loadConfig($('config-select').value);
$('config-reload').onclick = () => loadConfig($('config-select').value);
$('config-text').onchange = buildConfigFields;
$('config-apply').onclick = applyConfig;
$('filter').oninput = applyFilter;
$('set-form').onsubmit = (e) => {
  e.preventDefault();
  const signal = $('set-signal').value, value = Number($('set-value').value);
  if (!signal || $('set-value').value === '' || !Number.isFinite(value)) { message('set: enter a number', 'error'); return; }
  send({ cmd: 'set', signal, value });
};
// The e-stop key: Escape anywhere on the page except while typing (a text field's own Escape,
// closing a select's list or undoing an edit, is no emergency).
function typingIn(el) {
  if (!el || el === document.body) return false;
  if (el.isContentEditable) return true;
  const tag = el.tagName;
  if (tag === 'TEXTAREA' || tag === 'SELECT') return true;
  if (tag !== 'INPUT') return false;
  return !['button', 'checkbox', 'radio', 'range', 'submit', 'reset', 'color', 'file', 'image'].includes((el.type || 'text').toLowerCase());
}
document.addEventListener('keydown', (e) => {
  if (e.key === 'Escape' && !typingIn(document.activeElement) && !state.ended) send({ cmd: 'estop' });
});
window.addEventListener('error', (e) => message('page error: ' + e.message, 'error'));

updateHealth();
loadMap();
connect();
