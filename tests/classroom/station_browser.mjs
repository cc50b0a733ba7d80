// Real-browser test of the instructor station's page: `cabsim classroom` and two real-time cabs
// on loopback (cab a with its own console), Debian's chromium driven by npm's playwright-core
// (tests/console's node_modules). The page lists both cabs (vehicle, state, link, cab a's console
// link with the station's token, none for cab b), draws both on the map, takes a screenshot;
// a click on cab a's Pause sends the command and the cab goes paused; a click on cab a's row
// opens its console in a new tab; e-stop all asks first (cancelled: nothing sent), then e-stops
// both cabs, whose rows turn red with the e-stop alarm (a second screenshot).
// Exit 0 pass, 1 fail, 77 skipped (no chromium or no node_modules: `npm ci` in tests/console).
// Usage: node station_browser.mjs CABSIM
import { spawn, spawnSync } from 'node:child_process';
import { existsSync, mkdtempSync, rmSync } from 'node:fs';
import { createServer } from 'node:net';
import { createRequire } from 'node:module';
import { tmpdir } from 'node:os';
import { dirname, join } from 'node:path';
import { fileURLToPath } from 'node:url';

const here = dirname(fileURLToPath(import.meta.url));
const CHROMIUM = process.env.CABSIM_CHROMIUM || '/usr/bin/chromium';
const CABSIM = process.argv[2] || join(here, '../../build/cabsim');
const SHOT = process.env.CABSIM_STATION_SCREENSHOT || join(tmpdir(), 'cabsim_station.png');
const SHOT_ESTOP = SHOT.replace(/\.png$/, '_estop.png');
const TOKEN = 'station-browser-token-42';
const ROOM = 'station-browser';
const DOMAIN = String(160 + (process.pid % 60));  // a DDS domain of its own (other tests and runs do not see it)

function skip(why) { console.log('SKIP: ' + why); process.exit(77); }
if (!existsSync(CHROMIUM)) skip(CHROMIUM + ' not found (apt-get install chromium)');
let chromium;
try {
  chromium = createRequire(join(here, '../console/package.json'))('playwright-core').chromium;
} catch (e) {
  skip('playwright-core not installed in tests/console/node_modules (cd tests/console && npm ci)');
}
if (!existsSync(CABSIM)) { console.error('FAIL: no cabsim executable ' + CABSIM); process.exit(1); }

const sleep = (ms) => new Promise((r) => setTimeout(r, ms));
const procs = [];
let failed = false;
function check(ok, what) {
  console.log((ok ? 'ok   ' : 'FAIL ') + what);
  if (!ok) failed = true;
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
const freePort = () => new Promise((resolve) => {
  const s = createServer();
  s.listen(0, '127.0.0.1', () => { const p = s.address().port; s.close(() => resolve(p)); });
});

const env = Object.assign({}, process.env, {
  CABSIM_CONSOLE_TOKEN: TOKEN,
  CYCLONEDDS_URI: '<CycloneDDS><Domain><General><Interfaces><NetworkInterface name="lo"/></Interfaces></General></Domain></CycloneDDS>',
});
const out = mkdtempSync(join(tmpdir(), 'cabsim-station-browser-'));
function start(args, logName) {
  const p = spawn(CABSIM, args, { env, stdio: ['ignore', 'pipe', 'pipe'] });
  p.text = '';
  p.stdout.on('data', (d) => { p.text += d; });
  p.stderr.on('data', (d) => { p.text += d; });
  p.logName = logName;
  procs.push(p);
  return p;
}
function startCab(id, more) {
  return start(['run', '--headless', '--classroom', ROOM, '--dds-domain', DOMAIN, '--cab-id', id, '--duration', '600',
    '--log', join(out, id + '.csv'), '--summary', join(out, id + '.json'), '--record', join(out, id + '.cbrec'), ...more], 'cab ' + id);
}

let context, profile;
try {
  const station = start(['classroom', '--classroom', ROOM, '--dds-domain', DOMAIN, '--console', '0'], 'station');
  const port = await waitFor(() => { const m = station.text.match(/station at http:\/\/127\.0\.0\.1:(\d+)\//); return m && m[1]; },
    30000, 'the station to print its address');
  const consoleA = await freePort();
  // --trainee where this build's run has it (the record's trainee is "" without).
  const help = spawnSync(CABSIM, ['run', '--help'], { encoding: 'utf8' }).stdout || '';
  const trainees = help.includes('--trainee') ? { a: 'Cpl. Ada <b>Lovelace</b>', b: 'Pte. Björn Ek' } : null;
  const trainee = (id) => (trainees ? ['--trainee', trainees[id]] : []);
  startCab('a', ['--classroom-slot', '0', '--console', String(consoleA), ...trainee('a')]);
  startCab('b', ['--classroom-slot', '1', ...trainee('b')]);
  const url = 'http://127.0.0.1:' + port + '/?token=' + TOKEN;

  profile = mkdtempSync(join(tmpdir(), 'cabsim-chromium-'));
  context = await chromium.launchPersistentContext(profile, {
    executablePath: CHROMIUM, headless: true, viewport: { width: 1500, height: 950 },
    args: ['--no-sandbox', '--disable-gpu', '--disable-quic', '--no-first-run', '--disable-background-networking',
      '--disable-component-update', '--disable-sync'],
  });
  const page = context.pages()[0] || await context.newPage();
  const pageErrors = [];
  page.on('pageerror', (e) => pageErrors.push(e.message));
  page.on('console', (m) => { if (m.type() === 'error') pageErrors.push(m.text()); });
  await page.goto(url);
  await waitFor(() => page.textContent('#ws-state').then((t) => t.includes('ready')), 15000, 'the command channel');
  await waitFor(() => page.$$eval('#cab-rows tr', (rows) => rows.length === 2 &&
    rows.every((r) => r.querySelector('.link').textContent === 'ok')), 60000, 'two live cabs on the page');
  check(true, 'the page lists two live cabs');
  const rowText = (id) => page.textContent('#cab-rows tr[data-cab="' + id + '"]');
  const a = await rowText('a'), b = await rowText('b');
  check(a.includes('light_utility_4x4') && a.includes('running'), 'cab a\'s row: ' + a);
  check(b.includes('running'), 'cab b\'s row: ' + b);
  if (trainees) {
    const shown = await page.$$eval('#cab-rows td.trainee', (tds) => tds.map((t) => t.textContent + '|' + t.children.length));
    check(shown[0] === trainees.a + '|0' && shown[1] === trainees.b + '|0', 'the trainees, as text (no markup): ' + shown.join(', '));
  } else {
    console.log('note: this cabsim run has no --trainee: the trainee check is skipped');
  }
  const hrefA = await waitFor(() => page.getAttribute('#cab-rows tr[data-cab="a"] td.console a', 'href').catch(() => null), 10000,
    'cab a\'s console link');
  check(hrefA === 'http://127.0.0.1:' + consoleA + '/?token=' + TOKEN, 'cab a\'s console link carries the station\'s token: ' + hrefA);
  check((await page.textContent('#cab-rows tr[data-cab="b"] td.console')) === 'none', 'cab b has no console link');
  const speed = await page.textContent('#cab-rows tr[data-cab="a"] td.speed');
  check(!Number.isNaN(parseFloat(speed)), 'speed in km/h: ' + speed);
  const onMap = await page.$$eval('#map g.cab', (gs) => gs.map((g) => g.dataset.cab).sort().join(','));
  check(onMap === 'a,b', 'both cabs on the map: ' + onMap);
  await waitFor(() => page.textContent('#map-legend').then((t) => t.trim()), 10000, 'the terrain map');
  check(await page.$('#map image') !== null, 'the map shows the terrain');
  await sleep(500);
  await page.screenshot({ path: SHOT });
  check(true, 'screenshot ' + SHOT);

  // Pause cab a with its row's button: acknowledged, and the cab itself goes paused.
  await page.click('#cab-rows tr[data-cab="a"] button[data-action="pause"]');
  await waitFor(() => page.textContent('#message').then((t) => t.includes('sent: pause → cab a')), 5000, 'the pause\'s ack');
  await waitFor(() => rowText('a').then((t) => t.includes('paused')), 10000, 'cab a to show paused');
  check(true, 'pause reached cab a (its record says paused)');
  check((await rowText('b')).includes('running'), 'cab b still runs');

  // A click on cab a's row opens its console in a new tab.
  const [tab] = await Promise.all([context.waitForEvent('page'), page.click('#cab-rows tr[data-cab="a"] td.trainee')]);
  await tab.waitForLoadState();
  check(tab.url() === hrefA, 'the row opened cab a\'s console: ' + tab.url());
  check((await tab.title()).includes('instructor console'), 'and it is the console page: ' + (await tab.title()));
  await tab.close();

  // E-stop all asks first: cancelled, nothing is sent; accepted, both cabs e-stop.
  page.once('dialog', (d) => d.dismiss());
  await page.click('#all-estop');
  await waitFor(() => page.textContent('#message').then((t) => t.includes('cancelled')), 5000, 'the cancel');
  await sleep(1500);
  check(!(await rowText('a')).includes('estop') && !(await rowText('b')).includes('estop'), 'a cancelled e-stop sent nothing');
  let asked = '';
  page.once('dialog', (d) => { asked = d.message(); d.accept(); });
  await page.click('#all-estop');
  check(asked.includes('every cab'), 'e-stop all asked: ' + asked);
  await waitFor(() => page.$$eval('#cab-rows tr', (rows) => rows.length === 2 && rows.every((r) => r.classList.contains('alarm'))),
    15000, 'both rows to show an alarm');
  const chips = await page.$$eval('#cab-rows .alarm-chip', (cs) => cs.map((c) => c.textContent + ':' + getComputedStyle(c).backgroundColor));
  check(chips.some((c) => c.startsWith('estop:rgb(255, 77, 77)')), 'the e-stop alarm is shown in red: ' + chips.join(' '));
  await page.screenshot({ path: SHOT_ESTOP });
  check(true, 'screenshot ' + SHOT_ESTOP);
  check(pageErrors.length === 0, 'no errors on the page' + (pageErrors.length ? ': ' + pageErrors.join('; ') : ''));
} catch (e) {
  check(false, e.message);
  for (const p of procs) console.log('--- ' + p.logName + ':\n' + p.text.slice(-1500));
} finally {
  if (context) await context.close().catch(() => {});
  for (const p of procs) p.kill('SIGKILL');
  if (profile) rmSync(profile, { recursive: true, force: true });
  rmSync(out, { recursive: true, force: true });
}
process.exit(failed ? 1 : 0);
