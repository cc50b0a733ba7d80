// Real-browser test of the instructor console: Debian's chromium, driven by npm's playwright-core,
// opens the page of a real session (console_session_server: the default scenario, paced in real
// time), sees the speed change, pauses and sees the simulation time stop, resumes, sets a surface
// friction scale and sees the signal change, sees an out-of-range set refused, presses a fault
// button (or sees that the build has none), presses e-stop and re-engages, chooses another
// scenario and sees the session restart with it, then opens the review of the first session's
// recording, sees the e-stop marked, scrubs it (the readouts show the sample at that time),
// plays and pauses it; chooses the obstacle exercise and sees its messages, score and penalties
// live (and a page opened later sees them too); checks that Escape e-stops only outside text
// fields; ends the session and sees the page say so with its controls off. With CABSIM_CONSOLE_TLS=1 all of it runs over HTTPS and WSS, with a
// throwaway self-signed certificate made here by `openssl req` (the browser told to accept it),
// and it checks too that plain HTTP on that port is told to use HTTPS and that a WebSocket from
// another page (another origin) is refused.
// Exit 0 pass, 1 fail, 77 skipped (no chromium or no node_modules; `npm ci` in tests/console).
import { spawn, spawnSync } from 'node:child_process';
import http from 'node:http';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const CHROMIUM = process.env.CABSIM_CHROMIUM || '/usr/bin/chromium';
const SERVER = process.env.CABSIM_CONSOLE_SERVER || join(here, '../../build/tests/console/console_session_server');
const TLS = process.env.CABSIM_CONSOLE_TLS === '1';
const SHOT = process.env.CABSIM_CONSOLE_SCREENSHOT || join(tmpdir(), TLS ? 'cabsim_console_https.png' : 'cabsim_console.png');

function skip(why) { console.log('SKIP: ' + why); process.exit(77); }
if (!existsSync(CHROMIUM)) skip(CHROMIUM + ' not found (apt-get install chromium)');
let chromium;
try {
  chromium = createRequire(join(here, 'package.json'))('playwright-core').chromium;
} catch (e) {
  skip('playwright-core not installed in tests/console/node_modules (cd tests/console && npm ci)');
}
if (!existsSync(SERVER)) { console.error('FAIL: no server executable ' + SERVER); process.exit(1); }

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const figures = {};
let server, context, profile, recordings, certDir;
let failed = false;
function check(ok, what) {
  console.log((ok ? 'ok   ' : 'FAIL ') + what);
  if (!ok) failed = true;
}

async function startServer() {
  recordings = mkdtempSync(join(tmpdir(), 'cabsim-recordings-'));
  const args = ['600', recordings];
  if (TLS) {
    certDir = mkdtempSync(join(tmpdir(), 'cabsim-cert-'));
    const made = spawnSync('openssl', ['req', '-x509', '-newkey', 'rsa:2048', '-nodes', '-subj', '/CN=localhost', '-days', '1',
      '-keyout', join(certDir, 'key.pem'), '-out', join(certDir, 'cert.pem')], { stdio: 'ignore' });
    if (made.status !== 0) throw new Error('openssl req could not make a certificate');
    args.push(join(certDir, 'cert.pem'), join(certDir, 'key.pem'));
  }
  server = spawn(SERVER, args, { stdio: ['pipe', 'pipe', 'inherit'] });
  return new Promise((resolve, reject) => {
    let out = '';
    const timer = setTimeout(() => reject(new Error('server did not print its URL in 60 s')), 60000);
    server.stdout.on('data', (d) => {
      out += d;
      const m = out.match(/CONSOLE_URL (\S+)/);
      if (m) { clearTimeout(timer); resolve(m[1]); }
    });
    server.on('exit', (code) => reject(new Error('server exited with ' + code)));
  });
}

// Over HTTPS: plain HTTP to the same port is answered 400 saying to use HTTPS; a WebSocket opened
// by another page (about:blank: an opaque origin, as from a file or a sandboxed frame) is refused
// while the console's own page opens one.
async function checkTheNetworkGuards(ctx, url, token) {
  const u = new URL(url);
  const plain = await new Promise((resolve, reject) => {
    http.get({ host: u.hostname, port: u.port, path: '/api/signals', headers: { Authorization: 'Bearer ' + token } }, (res) => {
      let body = '';
      res.on('data', (d) => { body += d; });
      res.on('end', () => resolve({ status: res.statusCode, body }));
    }).on('error', reject);
  });
  check(plain.status === 400 && plain.body.includes('HTTPS only'), 'plain HTTP on the HTTPS port: ' + plain.status + ' ' + plain.body);
  const other = await ctx.newPage();
  const opened = await other.evaluate((wsUrl) => new Promise((resolve) => {
    const ws = new WebSocket(wsUrl);
    ws.onopen = () => { ws.close(); resolve(true); };
    ws.onerror = () => resolve(false);
    setTimeout(() => resolve(false), 5000);
  }), 'wss://' + u.host + '/ws?token=' + encodeURIComponent(token));
  await other.close();
  check(!opened, 'a WebSocket from another origin (about:blank) is refused');
}

async function waitFor(fn, timeoutMs, what) {
  const end = Date.now() + timeoutMs;
  for (;;) {
    const v = await fn();
    if (v) return v;
    if (Date.now() > end) throw new Error('timed out waiting for ' + what);
    await sleep(100);
  }
}

try {
  const url = await startServer();
  const token = new URL(url).searchParams.get('token');
  profile = mkdtempSync(join(tmpdir(), 'cabsim-chromium-'));
  check(url.startsWith(TLS ? 'https://' : 'http://'), 'the console is at ' + url.replace(/token=.*/, 'token=…'));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, viewport: { width: 1400, height: 1100 }, ignoreHTTPSErrors: TLS,
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const page = context.pages()[0] || await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => {  // failed loads are checked by URL below
    if (m.type() === 'error' && !m.text().startsWith('Failed to load resource')) pageErrors.push(m.text());
  });
  let bareUrl = '';
  page.on('response', (r) => { if (r.status() >= 400 && r.url() !== bareUrl) pageErrors.push(r.status() + ' ' + r.url()); });

  // Without the token: 401.
  bareUrl = url.replace(/\?token=.*/, '');
  const bare = await page.goto(bareUrl);
  check(bare.status() === 401, 'the page without the token is refused (' + bare.status() + ')');

  const t0 = Date.now();
  await page.goto(url);
  await waitFor(() => page.textContent('#ws-state').then((t) => t.includes('live')), 15000, 'the WebSocket');
  figures.connect_ms = Date.now() - t0;
  check(true, 'page loaded and live in ' + figures.connect_ms + ' ms');
  const legend = await waitFor(() => page.textContent('#map-legend').then((t) => t.trim() || null), 10000, 'the map');
  check(legend.includes('asphalt_dry') && legend.includes('mud'), 'the map shows the terrain surfaces: ' + legend);
  // The trainee the session names, near the top, as text (its '<i>' is no element).
  const trainee = await waitFor(() => page.textContent('#trainee').then((t) => (t.includes('Novák') ? t : null)), 10000, 'the trainee');
  check(trainee === 'trainee: Pte. Jan Novák <i>&' && await page.isVisible('#trainee') && !(await page.$('#trainee i')),
    'the trainee is shown: ' + trainee);
  const stateTrainee = await page.evaluate(() => api('/api/state').then((j) => j.trainee));
  check(stateTrainee === 'Pte. Jan Novák <i>&', 'the state names the trainee: ' + stateTrainee);

  // The speed readout follows the session: the virtual driver drives off.
  const speeds = [];
  await waitFor(async () => {
    speeds.push(parseFloat(await page.textContent('#speed-readout')));
    return speeds.length > 2 && Math.max(...speeds) > 1.0 && new Set(speeds.filter((s) => !Number.isNaN(s))).size > 2;
  }, 30000, 'the speed to change');
  figures.speeds_kmh = speeds.slice(-5);
  check(true, 'speed readout changes: ' + speeds.slice(-5).join(', ') + ' km/h');

  // The platform's state as a word (motion/state): the session engages it at the start, it
  // ramps (engaging) and runs; the e-stop below stops it.
  const known = ['parked', 'engaging', 'running', 'parking', 'e-stop', 'fault'].map((w) => 'platform: ' + w);
  const first = await waitFor(() => page.textContent('#platform-state').then((t) => (t.includes('platform: ') ? t : null)), 10000, 'the platform state');
  const words = new Set([first]);
  await waitFor(async () => { const t = await page.textContent('#platform-state'); words.add(t); return t === 'platform: running'; }, 30000, 'the platform to run');
  figures.platform_words = [...words];
  check([...words].every((w) => known.includes(w)) && await page.isVisible('#platform-state') &&
        (await page.textContent('#platform-word')) === 'running', 'the platform state as a word: ' + [...words].join(' → '));
  await page.screenshot({ path: SHOT.replace(/\.png$/, '_platform.png'), fullPage: false });

  // Telemetry rate seen by the page.
  const rate = await page.evaluate(() => new Promise((resolve) => {
    let n = 0;
    const ws = new WebSocket((location.protocol === 'https:' ? 'wss://' : 'ws://') + location.host + '/ws?token=' +
                             encodeURIComponent(window.CABSIM_TOKEN));
    ws.onmessage = (e) => { if (JSON.parse(e.data).type === 'telemetry') ++n; };
    setTimeout(() => { ws.close(); resolve(n / 2); }, 2000);
  }));
  figures.telemetry_hz = rate;
  check(rate >= 10, 'telemetry at ' + rate + ' Hz (>= 10)');
  if (TLS) await checkTheNetworkGuards(context, url, token);

  // Pause: the simulation time stops; resume: it moves again.
  await page.click('#btn-pause');
  await waitFor(() => page.textContent('#sim-state').then((t) => t.includes('paused')), 5000, 'the paused state');
  const p1 = parseFloat(await page.textContent('#sim-time'));
  await sleep(1500);
  const p2 = parseFloat(await page.textContent('#sim-time'));
  figures.paused_time_s = [p1, p2];
  check(p1 === p2, 'paused: simulation time stands at ' + p1 + ' s after 1.5 s (' + p2 + ')');
  await page.click('#btn-resume');
  await waitFor(() => page.textContent('#sim-time').then((t) => parseFloat(t) > p2 + 0.5), 5000, 'time to move again');
  check(true, 'resumed: simulation time moves on');

  // Set a friction scale through the form.
  const stateOf = (name) => page.evaluate(async (n) => {
    const r = await fetch('/api/state', { headers: { Authorization: 'Bearer ' + window.CABSIM_TOKEN } });
    return (await r.json()).signals[n];
  }, name);
  const before = await stateOf('surface/mud/mu_scale');
  const wanted = before === 0.45 ? 0.55 : 0.45;
  await page.selectOption('#set-signal', 'surface/mud/mu_scale');
  await page.fill('#set-value', String(wanted));
  await page.click('#set-apply');
  const after = await waitFor(async () => { const v = await stateOf('surface/mud/mu_scale'); return v === wanted ? v : null; },
    5000, 'surface/mud/mu_scale to become ' + wanted);
  figures.mud_mu_scale = [before, after];
  check(after === wanted && before !== wanted, 'surface/mud/mu_scale ' + before + ' -> ' + after);

  // An out-of-range value is refused with a message naming the range, and nothing changes.
  await page.fill('#set-value', '5');
  await page.evaluate(() => document.getElementById('set-value').removeAttribute('max'));
  await page.click('#set-apply');
  const msg = await waitFor(() => page.textContent('#messages li:first-child').then((t) => (t && t.includes('range') ? t : null)),
    5000, 'the error message');
  check(msg.includes('[0, 2]'), 'out of range refused: ' + msg.trim());
  check((await stateOf('surface/mud/mu_scale')) === wanted, 'the refused value was not applied');

  // Faults: the panel is built from the writable fault/ signals; a button sets one.
  const faultButtons = await page.$$('#faults button.fault-btn');
  if (faultButtons.length) {
    const name = await faultButtons[0].getAttribute('data-signal');
    const was = await stateOf(name);
    await faultButtons[0].click();
    const now = await waitFor(async () => { const v = await stateOf(name); return v !== was ? String(v) : null; }, 5000, name + ' to change');
    figures.fault = [name, was, Number(now)];
    check(Number(now) === (was ? 0 : 1), 'fault button: ' + name + ' ' + was + ' -> ' + now);
    await page.click('#faults button.fault-btn[data-signal="' + name + '"]');  // and back
    await waitFor(async () => (await stateOf(name)) === was, 5000, name + ' to return');
  } else {
    const faultText = await page.textContent('#faults');
    check(faultText.includes('no fault signals'), 'no fault signals in this build: the panel says so');
  }

  // E-stop and re-engage, so that the first session's recording has an e-stop to mark.
  await page.click('#btn-estop');
  await waitFor(() => page.textContent('#estop-state').then((t) => t.includes('ACTIVE')), 5000, 'the e-stop');
  const stopped = await waitFor(() => page.textContent('#platform-state').then((t) => (t !== 'platform: running' ? t : null)), 5000, 'the platform to stop');
  check(known.includes(stopped), 'e-stop: the platform is no longer running: ' + stopped);
  await sleep(1000);
  await page.click('#btn-engage');
  await waitFor(() => page.textContent('#estop-state').then((t) => t.includes('off')), 5000, 'the re-engage');
  check(true, 'e-stop pressed and released');

  // Choose another scenario: the session restarts with it under the same console.
  const scenarioNames = await page.$$eval('#scenario-select option[data-kind="scenario"]', (os) => os.map((o) => o.dataset.name));
  check(scenarioNames.includes('slalom') && scenarioNames.includes('default'), 'scenarios listed: ' + scenarioNames.join(', '));
  const beforeSwitch = parseFloat(await page.textContent('#sim-time'));
  await page.selectOption('#scenario-select', 'scenario:slalom');
  await page.click('#btn-scenario');
  const current = await waitFor(() => page.textContent('#scenario-current').then((t) => (t.includes('slalom') ? t : null)),
    20000, 'the slalom session');
  const afterSwitch = parseFloat(await page.textContent('#sim-time'));
  check(afterSwitch < beforeSwitch, 'scenario chosen: ' + current.trim() + ' (t ' + beforeSwitch + ' -> ' + afterSwitch + ' s)');

  // Review the first session's recording (complete now that it ended).
  await page.click('#rec-refresh');
  await waitFor(() => page.$('#rec-list button[data-name="session-0.cbrec"]'), 10000, 'the recording in the list');
  const tReview = Date.now();
  await page.click('#rec-list button[data-name="session-0.cbrec"]');
  const ready = await waitFor(() => page.textContent('#review-state').then((t) => (t.startsWith('ready') ? t : null)), 60000, 'the review');
  figures.review_ms = Date.now() - tReview;
  check(true, 'review ' + ready + ' in ' + figures.review_ms + ' ms');
  const kinds = await page.$$eval('#review-events li', (ls) => ls.map((l) => l.dataset.kind));
  check(kinds.includes('estop'), 'the e-stop is marked on the timeline: ' + kinds.join(', '));
  // The instructor's actions reach the timeline in words; an injected fault is the fault, no stall.
  const texts = await page.$$eval('#review-events li', (ls) => ls.map((l) => l.dataset.kind + ': ' + l.textContent));
  check(texts.some((t) => t.startsWith('action: ') && t.includes('paused')) && texts.some((t) => t.includes('resumed')) &&
        texts.some((t) => t.includes('friction of mud scaled to')), 'pause, resume and the friction set are on the timeline');
  if (figures.fault) {
    check(texts.some((t) => t.startsWith('fault: ') && t.includes(figures.fault[0] === 'fault/engine_failure' ? 'engine failure' : 'injected')) &&
          !kinds.includes('stall'), 'the injected ' + figures.fault[0] + ' is marked as the fault, not a stall: ' + texts.join(' | '));
  }
  const review = await page.evaluate(async () => {
    const r = await fetch('/api/recordings/session-0.cbrec/review', { headers: { Authorization: 'Bearer ' + window.CABSIM_TOKEN } });
    return r.json();
  });
  const mid = Math.round(review.duration_s * 5) / 10;  // half way, on a 0.1 s sample
  await page.$eval('#review-scrub', (el, v) => { el.value = String(v); el.dispatchEvent(new Event('input')); }, mid);
  const speedCol = review.columns.indexOf('speed');
  const sample = review.samples.filter((s) => s[0] <= mid + 1e-9).pop();
  const shown = await page.textContent('#review-speed');
  figures.review_scrub = { t: mid, speed_kmh: shown };
  check(parseFloat(await page.textContent('#review-time')) === Number(mid.toFixed(1)) &&
        shown === (sample[speedCol] * 3.6).toFixed(1), 'scrubbed to ' + mid + ' s: speed ' + shown + ' km/h as recorded');
  await page.click('#review-play');
  await sleep(1000);
  await page.click('#review-pause');
  const p3 = parseFloat(await page.textContent('#review-time'));
  await sleep(600);
  const p4 = parseFloat(await page.textContent('#review-time'));
  check(p3 > mid + 0.3 && p3 === p4, 'review plays (' + mid + ' -> ' + p3 + ' s) and pauses (' + p4 + ' s)');
  // The review's map is drawn from the recording's own terrain: ground pixels, not the empty dark.
  const ground = await page.$eval('#review-map', (c) => {
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let lit = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] + d[i + 1] + d[i + 2] > 120) ++lit;
    return lit / (d.length / 4);
  });
  check(review.map && review.map.columns > 0 && ground > 0.3, 'the review map shows the recording\'s terrain (' + (100 * ground).toFixed(0) + ' % ground)');

  // The exercises are offered beside the scenarios; choosing one scores the next session, and
  // the page shows its score, its messages and each penalty as it happens (live, with its time).
  const exerciseOptions = await page.$$eval('#scenario-select option[data-kind="exercise"]', (os) => os.map((o) => o.dataset.name));
  check(exerciseOptions.includes('slalom') && exerciseOptions.includes('obstacle'), 'exercises offered: ' + exerciseOptions.join(', '));
  check(await page.textContent('#ex-none').then((t) => t.includes('free driving')) && await page.isVisible('#ex-none'),
    'a scenario alone: the exercise card says it is free driving');
  await page.selectOption('#scenario-select', 'exercise:obstacle');
  await page.click('#btn-scenario');
  const exTitle = await waitFor(() => page.textContent('#ex-title').then((t) => (t.includes('bstacle') ? t : null)), 20000, 'the obstacle exercise');
  check(await page.isVisible('#ex-body') && (await page.textContent('#scenario-current')).includes('exercise'),
    'exercise chosen: ' + exTitle + '; ' + (await page.textContent('#scenario-current')).trim());
  const firstMessage = await waitFor(() => page.$$eval('#ex-messages li', (ls) => ls.map((l) => l.textContent).find((t) => t.includes('Drive on')) || null),
    10000, 'the exercise\'s first message');
  check(/^t = 0\.5 s/.test(firstMessage), 'the exercise\'s message to the trainee, with its time: ' + firstMessage);
  const score0 = await page.textContent('#ex-score');
  check(score0 === '100', 'the score so far: ' + score0 + ' ' + (await page.textContent('#ex-of')));
  // The virtual driver hits the barrier that appears (t = 8 s): the penalty appears as it happens.
  const penalty = await waitFor(() => page.textContent('#ex-penalties li:first-child').then((t) => (t && t.startsWith('t = ') ? t : null)),
    45000, 'a penalty');
  const live = await page.evaluate(() => api('/api/exercise'));
  const pens = live.events.filter((e) => e.kind === 'penalty');
  const scoreNow = parseFloat(await page.textContent('#ex-score'));
  figures.exercise = { penalty, score: scoreNow, penalties: pens.length };
  check(pens.length > 0 && pens.some((e) => penalty.includes(e.what) && penalty.startsWith('t = ' + e.t.toFixed(1) + ' s')),
    'a penalty as it happens, with its time and words: ' + penalty);
  check(scoreNow < 100, 'the score falls with the penalties: ' + scoreNow);
  const marked = await page.$eval('#chart-speed', (c) => {  // the strip chart marks it (a red line)
    const d = c.getContext('2d').getImageData(0, 0, c.width, c.height).data;
    let red = 0;
    for (let i = 0; i < d.length; i += 4) if (d[i] > 150 && d[i] > 2 * d[i + 1] && d[i] > 2 * d[i + 2]) ++red;
    return red;
  });
  check(marked > 20, 'the live strip chart marks the exercise events (' + marked + ' red pixels)');
  // A page opened now gets the session's events so far, not only the new ones.
  const late = await context.newPage();
  await late.goto(url);
  const lateCount = await waitFor(() => late.$$eval('#ex-penalties li', (ls) => ls.filter((l) => l.textContent.startsWith('t = ')).length || null),
    10000, 'the late page\'s penalties');
  check(lateCount >= pens.length, 'a page opened later lists the ' + lateCount + ' penalties so far');
  await late.close();

  // A last look with the vehicle moving, for the record.
  await sleep(2000);
  await page.screenshot({ path: SHOT, fullPage: true });
  figures.screenshot = SHOT;

  // Escape e-stops, but not while typing in a field.
  await page.click('#set-value');
  await page.keyboard.type('0.3');
  await page.keyboard.press('Escape');
  await sleep(800);
  check((await page.textContent('#estop-state')).includes('off'), 'Escape while typing in a field: no e-stop');
  await page.click('#filter');
  await page.keyboard.press('Escape');
  await sleep(800);
  check((await page.textContent('#estop-state')).includes('off'), 'Escape in the signal filter: no e-stop');
  await page.click('#ex-title');  // text, not a field
  await page.keyboard.press('Escape');
  await waitFor(() => page.textContent('#estop-state').then((t) => t.includes('ACTIVE')), 5000, 'the Escape e-stop');
  check(true, 'Escape outside a field: e-stop');
  await page.click('#btn-engage');
  await waitFor(() => page.textContent('#estop-state').then((t) => t.includes('off')), 5000, 'the re-engage');

  // End session: the page says the session ended and turns its controls off, no "reconnecting".
  page.once('dialog', (d) => d.accept());
  await page.click('#btn-stop');
  const ended = await waitFor(() => page.textContent('#ended').then((t) => (t && t.includes('ended') ? t : null)), 10000, 'the ended banner');
  await sleep(2500);
  const wsState = await page.textContent('#ws-state');
  const enabled = await page.$$eval('button, input, select, textarea', (els) => els.filter((e) => !e.disabled).map((e) => e.id || e.tagName));
  figures.ended = { banner: ended, ws: wsState };
  check(ended.includes('ended from the console') && await page.isVisible('#ended'), 'after End session: ' + ended);
  check(wsState === 'console: session ended', 'the link pill says the session ended, not reconnecting: ' + wsState);
  check(enabled.length === 0, 'every control is disabled' + (enabled.length ? ': ' + enabled.join(', ') : ''));
  await page.screenshot({ path: SHOT.replace(/\.png$/, '_ended.png'), fullPage: true });
  check(pageErrors.length === 0, 'no script errors on the page' + (pageErrors.length ? ': ' + pageErrors.join('; ') : ''));
  void token;
} catch (e) {
  console.log('FAIL ' + e.message);
  failed = true;
} finally {
  if (context) await context.close().catch(() => {});
  if (profile) rmSync(profile, { recursive: true, force: true });
  if (server) {
    server.stdin.end();
    if (server.exitCode === null) await new Promise((r) => { server.on('exit', r); setTimeout(r, 3000); });
    if (server.exitCode === null) server.kill('SIGKILL');
  }
  if (recordings) rmSync(recordings, { recursive: true, force: true });
  if (certDir) rmSync(certDir, { recursive: true, force: true });
}
console.log(JSON.stringify(figures));
process.exit(failed ? 1 : 0);
