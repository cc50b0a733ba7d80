// The instructor station's page: polls GET /api/classroom (4 Hz) for the roster, draws a row per
// cab and every cab on one map, and sends the instructor's commands over the WebSocket
// ({"cmd": "classroom", "action": "pause"|"resume"|"estop", "cab": ID|"*"}). Everything the
// network gave (trainee names, ids) is shown as text, never as markup.
'use strict';

const TOKEN = window.CABSIM_TOKEN || '';
const POLL_MS = 250;
const COLOURS = ['#4fb3ff', '#f0b43c', '#3ecf6e', '#ff7ad9', '#b48cff', '#ff9c4d', '#4de0d0', '#e8e85a'];
const state = { cabs: [], colours: {}, map: null, mapImage: null, ws: null, wsOpen: false, nextId: 1, pending: {},
                pollOk: false, classroom: '' };

const $ = (id) => document.getElementById(id);
const el = (tag, cls, text) => {
  const e = document.createElement(tag);
  if (cls) e.className = cls;
  if (text !== undefined) e.textContent = text;
  return e;
};
const fmt = (v, d) => (typeof v === 'number' && isFinite(v) ? v.toFixed(d) : '—');

function api(path) {
  return fetch(path, { headers: { Authorization: 'Bearer ' + TOKEN }, cache: 'no-store' }).then((r) => {
    if (!r.ok) throw new Error(path + ': HTTP ' + r.status);
    return r.json();
  });
}

function message(text, kind) {
  const m = $('message');
  m.textContent = text;
  m.className = 'message ' + (kind || '');
}

function pill(id, text, kind) {
  const p = $(id);
  p.textContent = text;
  p.className = 'pill ' + (kind || '');
}

// ---- commands ------------------------------------------------------------------------------
function connect() {
  const proto = location.protocol === 'https:' ? 'wss' : 'ws';
  const ws = new WebSocket(proto + '://' + location.host + '/ws?token=' + encodeURIComponent(TOKEN));
  state.ws = ws;
  ws.onopen = () => { state.wsOpen = true; pill('ws-state', 'commands: ready', 'ok'); };
  ws.onclose = () => {
    state.wsOpen = false;
    pill('ws-state', 'commands: reconnecting', 'bad');
    setTimeout(connect, 1000);
  };
  ws.onmessage = (ev) => {
    let m;
    try { m = JSON.parse(ev.data); } catch (e) { return; }
    if (m.type !== 'ack' && m.type !== 'error') return;
    const what = state.pending[m.id] || '';
    delete state.pending[m.id];
    if (m.type === 'ack') message('sent: ' + what, 'ok');
    else message('refused: ' + what + ': ' + m.error, 'error');
  };
}

function send(action, cab) {
  const who = cab === '*' ? 'every cab' : 'cab ' + cab;
  const what = cab === '*' ? 'Every platform goes to its safe state and every session stops.'
                           : 'Its platform goes to its safe state and its session stops.';
  if (action === 'estop' && !window.confirm('E-stop ' + who + '? ' + what)) {
    message('e-stop of ' + who + ' cancelled');
    return;
  }
  if (!state.ws || !state.wsOpen) { message('not connected: ' + action + ' of ' + who + ' not sent', 'error'); return; }
  const id = state.nextId++;
  state.pending[id] = action + ' → ' + who;
  state.ws.send(JSON.stringify({ cmd: 'classroom', action, cab, id }));
}

// ---- the roster ----------------------------------------------------------------------------
function colourOf(id) {
  if (!state.colours[id]) state.colours[id] = COLOURS[Object.keys(state.colours).length % COLOURS.length];
  return state.colours[id];
}

function consoleLink(cab) {
  if (!cab.console_url) return null;
  const u = cab.console_url + (cab.console_url.includes('?') ? '&' : '?') + 'token=' + encodeURIComponent(TOKEN);
  return /^https?:\/\//.test(u) ? u : null;  // only a web address, never a script URL from the network
}

// A cab's row is made once and updated in place each poll, so a click that spans a poll is
// never lost to a redrawn row.
const rows = new Map();
const CELLS = ['id', 'trainee', 'vehicle', 'exercise', 'state', 'speed', 'score', 'link', 'alarms', 'console', 'cmds'];

function makeRow(id) {
  const tr = el('tr');
  tr.dataset.cab = id;
  const cells = {};
  for (const name of CELLS) {
    cells[name] = el('td', name + (name === 'speed' || name === 'score' ? ' num' : ''));
    tr.appendChild(cells[name]);
  }
  for (const [action, label, cls] of [['pause', 'Pause', ''], ['resume', 'Resume', ''], ['estop', 'E-stop', 'danger']]) {
    const b = el('button', 'small ' + cls, label);
    b.dataset.action = action;
    b.addEventListener('click', (ev) => { ev.stopPropagation(); send(action, id); });
    cells.cmds.appendChild(b);
  }
  // A click on the row (not on a button or the link) opens that cab's own console.
  tr.addEventListener('click', (ev) => {
    if (ev.target.closest('a, button')) return;
    const cab = state.cabs.find((c) => c.id === id);
    const href = cab && consoleLink(cab);
    if (href) window.open(href, '_blank', 'noopener');
    else message('cab ' + id + ' has no console (its run has no --console)');
  });
  return { tr, cells };
}

function updateRow(r, cab) {
  const c = r.cells, alarms = cab.alarms || [];
  r.tr.classList.toggle('alarm', alarms.length > 0);
  r.tr.classList.toggle('stale', !!cab.stale);
  const sw = el('span', 'swatch');
  sw.style.background = colourOf(cab.id);
  c.id.replaceChildren(sw, el('span', 'id', cab.id));
  c.trainee.textContent = cab.trainee || '—';
  c.trainee.title = cab.trainee || '';
  c.vehicle.textContent = cab.vehicle || '—';
  c.vehicle.title = cab.vehicle || '';
  c.exercise.textContent = cab.exercise || '—';
  c.exercise.title = cab.exercise || '';
  c.state.replaceChildren(el('span', 'st ' + cab.state, cab.state));
  c.speed.textContent = fmt(cab.speed * 3.6, 1);
  c.score.textContent = fmt(cab.score, 1);
  c.link.replaceChildren(el('span', 'pill ' + (cab.stale ? 'bad' : 'ok'), cab.stale ? 'stale ' + fmt(cab.age_s, 1) + ' s' : 'ok'));
  if (alarms.length) c.alarms.replaceChildren(...alarms.map((a) => el('span', 'alarm-chip', a.replace('_', ' '))));
  else c.alarms.textContent = '—';
  const href = consoleLink(cab);
  const a = c.console.querySelector('a');
  if (!href) c.console.textContent = 'none';
  else if (!a || a.getAttribute('href') !== href) {
    const link = el('a', '', 'open ↗');
    link.href = href;
    link.target = '_blank';
    link.rel = 'noopener';
    c.console.replaceChildren(link);
  }
}

function drawRoster() {
  const body = $('cab-rows'), ids = new Set(state.cabs.map((c) => c.id));
  for (const [id, r] of rows) if (!ids.has(id)) { r.tr.remove(); rows.delete(id); }
  state.cabs.forEach((cab, i) => {  // in the roster's order (by id)
    if (!rows.has(cab.id)) rows.set(cab.id, makeRow(cab.id));
    const r = rows.get(cab.id);
    updateRow(r, cab);
    if (body.children[i] !== r.tr) body.insertBefore(r.tr, body.children[i] || null);
  });
  $('no-cabs').style.display = state.cabs.length ? 'none' : '';
  const alarmed = state.cabs.filter((c) => (c.alarms || []).length).length;
  pill('cab-count', 'cabs: ' + state.cabs.length + (state.cabs.some((c) => c.stale) ? ' (' + state.cabs.filter((c) => c.stale).length + ' stale)' : ''),
       state.cabs.length ? 'ok' : '');
  pill('alarm-count', 'alarms: ' + alarmed, alarmed ? 'bad' : 'ok');
  const events = [];
  for (const c of state.cabs) for (const e of c.events || []) events.push(Object.assign({ cab: c.id }, e));
  events.sort((a, b) => b.time_s - a.time_s);
  $('no-events').style.display = events.length ? 'none' : '';
  $('event-rows').replaceChildren(...events.slice(0, 30).map((e) => {
    const tr = el('tr');
    tr.appendChild(el('td', '', e.cab));
    tr.appendChild(el('td', 'num', fmt(e.time_s, 1)));
    tr.appendChild(el('td', '', e.criterion));
    tr.appendChild(el('td', '', e.what));
    tr.appendChild(el('td', 'num', fmt(e.penalty, 1)));
    return tr;
  }));
}

// ---- the map -------------------------------------------------------------------------------
const SVG = 'http://www.w3.org/2000/svg';
const svg = (tag, attrs, text) => {
  const e = document.createElementNS(SVG, tag);
  for (const k in attrs) e.setAttribute(k, attrs[k]);
  if (text !== undefined) e.textContent = text;
  return e;
};

// The terrain as an image (the cab console's shading of heights over the surfaces' colours).
function mapImage(m) {
  const cols = m.columns, rows = m.rows, cell = m.cell_m;
  const c = document.createElement('canvas');
  c.width = cols; c.height = rows;
  const g = c.getContext('2d'), data = g.createImageData(cols, rows);
  const H = (x, y) => m.heights[Math.min(rows - 1, Math.max(0, y)) * cols + Math.min(cols - 1, Math.max(0, x))] / 100;
  for (let r = 0; r < rows; ++r) {
    for (let k = 0; k < cols; ++k) {
      const dx = (H(k + 1, r) - H(k - 1, r)) / (2 * cell), dy = (H(k, r + 1) - H(k, r - 1)) / (2 * cell);
      const n = Math.hypot(dx, dy, 1);
      const shade = 0.6 + 0.5 * ((0.5 * dx - 0.5 * dy + 0.7071) / n - 0.7071);
      const col = (m.surface_colours && m.surface_colours[m.surfaces[r * cols + k]]) || [128, 128, 128];
      const o = ((rows - 1 - r) * cols + k) * 4;
      data.data[o] = Math.min(255, col[0] * shade); data.data[o + 1] = Math.min(255, col[1] * shade);
      data.data[o + 2] = Math.min(255, col[2] * shade); data.data[o + 3] = 255;
    }
  }
  g.putImageData(data, 0, 0);
  return c.toDataURL();
}

// The area shown: the terrain's, grown to hold every cab; without a terrain the cabs' own
// extent (at least 100 m across), so the map scales itself to the classroom.
function extent() {
  let x0 = Infinity, x1 = -Infinity, y0 = Infinity, y1 = -Infinity;
  const m = state.map;
  if (m) {
    x0 = m.origin_x - m.cell_m / 2; y0 = m.origin_y - m.cell_m / 2;
    x1 = x0 + m.columns * m.cell_m; y1 = y0 + m.rows * m.cell_m;
  }
  for (const c of state.cabs) {
    x0 = Math.min(x0, c.x - 20); x1 = Math.max(x1, c.x + 20); y0 = Math.min(y0, c.y - 20); y1 = Math.max(y1, c.y + 20);
  }
  if (!isFinite(x0)) { x0 = -50; x1 = 50; y0 = -50; y1 = 50; }
  const span = Math.max(100, x1 - x0, y1 - y0);
  return { cx: (x0 + x1) / 2, cy: (y0 + y1) / 2, span };
}

function drawMap() {
  const S = 600, g = $('map');
  const { cx, cy, span } = extent();
  const P = (x, y) => [(x - cx) / span * S + S / 2, S / 2 - (y - cy) / span * S];
  const parts = [];
  const m = state.map;
  if (m && state.mapImage) {
    const [ix, iy] = P(m.origin_x - m.cell_m / 2, m.origin_y - m.cell_m / 2 + m.rows * m.cell_m);
    parts.push(svg('image', { href: state.mapImage, x: ix, y: iy, width: m.columns * m.cell_m / span * S,
                              height: m.rows * m.cell_m / span * S, preserveAspectRatio: 'none' }));
  } else {  // a plain grid, at a round step
    const step = [10, 20, 50, 100, 200, 500, 1000, 2000, 5000].find((s) => span / s <= 12) || 10000;
    for (let x = Math.ceil((cx - span / 2) / step) * step; x <= cx + span / 2; x += step) {
      const [px] = P(x, 0);
      parts.push(svg('line', { x1: px, y1: 0, x2: px, y2: S, class: 'grid' }));
      parts.push(svg('text', { x: px + 2, y: S - 4, class: 'grid-label' }, x + ' m'));
    }
    for (let y = Math.ceil((cy - span / 2) / step) * step; y <= cy + span / 2; y += step) {
      const [, py] = P(0, y);
      parts.push(svg('line', { x1: 0, y1: py, x2: S, y2: py, class: 'grid' }));
      parts.push(svg('text', { x: 2, y: py - 2, class: 'grid-label' }, y + ' m'));
    }
  }
  for (const c of state.cabs) {
    const [x, y] = P(c.x, c.y);
    const deg = -(c.yaw || 0) * 180 / Math.PI;
    const alarm = (c.alarms || []).length > 0;
    const v = svg('g', { transform: 'translate(' + x.toFixed(1) + ' ' + y.toFixed(1) + ')', class: 'cab', 'data-cab': c.id,
                         opacity: c.stale ? 0.45 : 1 });
    if (alarm) v.appendChild(svg('circle', { r: 15, fill: 'none', stroke: '#ff4d4d', 'stroke-width': 2.5 }));
    v.appendChild(svg('path', { d: 'M 12 0 L -8 7 L -4 0 L -8 -7 Z', transform: 'rotate(' + deg.toFixed(1) + ')',
                                fill: colourOf(c.id), stroke: '#fff', 'stroke-width': 1.5 }));
    v.appendChild(svg('title', {}, c.id + (c.trainee ? ': ' + c.trainee : '') + ', ' + fmt(c.speed * 3.6, 0) + ' km/h'));
    v.appendChild(svg('text', { x: 14, y: -6 }, c.id));
    parts.push(v);
  }
  parts.push(svg('text', { x: 8, y: 18 }, 'N ↑   ' + span.toFixed(0) + ' m across'));
  g.replaceChildren(...parts);
}

function loadMap() {
  api('/api/map').then((m) => {
    state.map = m;
    state.mapImage = mapImage(m);
    const legend = $('map-legend'), seen = new Set(m.surfaces);
    legend.replaceChildren();
    m.surface_names.forEach((n, i) => {
      if (!seen.has(i)) return;
      const c = (m.surface_colours && m.surface_colours[i]) || [128, 128, 128], s = el('span'), sw = el('i');
      sw.style.background = 'rgb(' + c.join(',') + ')';
      s.appendChild(sw); s.appendChild(document.createTextNode(n));
      legend.appendChild(s);
    });
    $('map-note').textContent = 'the terrain of the station\'s scenario';
    drawMap();
  }).catch(() => { $('map-note').textContent = 'no terrain: a grid, scaled to the cabs'; drawMap(); });
}

// ---- polling -------------------------------------------------------------------------------
function poll() {
  api('/api/classroom').then((r) => {
    state.cabs = r.cabs || [];
    if (r.classroom !== undefined && r.classroom !== state.classroom) {
      state.classroom = r.classroom;
      $('classroom-name').textContent = '“' + r.classroom + '”';
      for (const e of document.querySelectorAll('.cr-name')) e.textContent = r.classroom;
      document.title = 'cabsim — instructor station — ' + r.classroom;
    }
    state.pollOk = true;
    pill('poll-state', 'station: live', 'ok');
    drawRoster();
    drawMap();
  }).catch((e) => {
    state.pollOk = false;
    pill('poll-state', 'station: ' + e.message, 'bad');
  }).finally(() => setTimeout(poll, POLL_MS));
}

function tick() { $('wall-clock').textContent = new Date().toLocaleTimeString(); }

$('all-pause').addEventListener('click', () => send('pause', '*'));
$('all-resume').addEventListener('click', () => send('resume', '*'));
$('all-estop').addEventListener('click', () => send('estop', '*'));
connect();
loadMap();
poll();
tick();
setInterval(tick, 1000);
