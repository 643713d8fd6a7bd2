// Opens a page in headless Chromium and reports what it shows, through the
// DevTools protocol over a pipe (no npm package, no WebSocket).
//
//   node browse.mjs URL [--before JS] [--wait ID]... [--until JS] [--linger MS]
//                   [--eval JS] [--screenshot FILE.png] [--size WxH]
//
// Runs `--before` in the page ahead of its own scripts, then waits (up to 60 s) until one of the elements `--wait` names has text, or
// `--until`'s expression is true, then `--linger` milliseconds more; prints
// `ID: TEXT` for each, `eval: RESULT` for `--eval`, and writes the
// screenshot. Exit status 0; 1 if nothing came or Chromium failed. The
// browser is $CHROMIUM, else `chromium`, with $CHROMIUM_FLAGS added.
import { spawn } from 'node:child_process';
import { writeFileSync } from 'node:fs';
import process from 'node:process';

const args = process.argv.slice(2);
const url = args.shift();
const waits = [], opts = { size: '1280x720' };
while (args.length) {
  const a = args.shift();
  if (a === '--wait') waits.push(args.shift());
  else if (a === '--eval') opts.eval = args.shift();
  else if (a === '--until') opts.until = args.shift();
  else if (a === '--before') opts.before = args.shift();
  else if (a === '--linger') opts.linger = Number(args.shift());
  else if (a === '--screenshot') opts.screenshot = args.shift();
  else if (a === '--size') opts.size = args.shift();
  else { console.error(`browse.mjs: unknown argument ${a}`); process.exit(2); }
}
if (!url) { console.error('usage: browse.mjs URL [--before JS] [--wait ID]... [--until JS] [--linger MS] [--eval JS] [--screenshot FILE] [--size WxH]'); process.exit(2); }
const [w, h] = opts.size.split('x').map(Number);
const extra = (process.env.CHROMIUM_FLAGS || '').split(' ').filter(Boolean);
const browser = spawn(process.env.CHROMIUM || 'chromium', [
  '--headless', '--no-sandbox', '--remote-debugging-pipe', '--no-first-run',
  '--disable-dev-shm-usage', `--window-size=${w},${h}`, ...extra, 'about:blank',
], { stdio: ['ignore', 'ignore', 'pipe', 'pipe', 'pipe'] });
let stderr = '';
browser.stderr.on('data', (d) => { stderr += d; });
const out = browser.stdio[3], input = browser.stdio[4];
let id = 0, buffer = '';
const pending = new Map(), listeners = [];
input.on('data', (chunk) => {
  buffer += chunk;
  let end;
  while ((end = buffer.indexOf('\0')) >= 0) {
    const msg = JSON.parse(buffer.slice(0, end));
    buffer = buffer.slice(end + 1);
    if (msg.id && pending.has(msg.id)) { pending.get(msg.id)(msg); pending.delete(msg.id); }
    else listeners.forEach((l) => l(msg));
  }
});
function send(method, params = {}, sessionId) {
  const msg = { id: ++id, method, params };
  if (sessionId) msg.sessionId = sessionId;
  out.write(JSON.stringify(msg) + '\0');
  return new Promise((resolve, reject) => pending.set(msg.id, (m) =>
    m.error ? reject(new Error(`${method}: ${m.error.message}`)) : resolve(m.result)));
}
const fail = (why) => { console.error(`browse.mjs: ${why}`); if (stderr) console.error(stderr.slice(-2000)); browser.kill(); process.exit(1); };
const timer = setTimeout(() => fail('nothing came within 60 s'), 60000);
browser.on('exit', (code) => { if (code) fail(`chromium exited with status ${code}`); });
try {
  const { targetId } = await send('Target.createTarget', { url: 'about:blank' });
  const { sessionId } = await send('Target.attachToTarget', { targetId, flatten: true });
  const s = (m, p) => send(m, p, sessionId);
  await s('Runtime.enable');
  listeners.push((m) => {
    if (m.method === 'Runtime.consoleAPICalled') console.error('console:', m.params.args.map((a) => a.value ?? a.description).join(' '));
    if (m.method === 'Runtime.exceptionThrown') console.error('exception:', m.params.exceptionDetails.exception?.description ?? m.params.exceptionDetails.text);
  });
  if (opts.before) {
    await s('Page.enable');
    await s('Page.addScriptToEvaluateOnNewDocument', { source: opts.before });
  }
  await s('Emulation.setDeviceMetricsOverride', { width: w, height: h, deviceScaleFactor: 1, mobile: false });
  await s('Page.navigate', { url });
  const value = async (expr) => (await s('Runtime.evaluate', { expression: expr, returnByValue: true, awaitPromise: true })).result.value;
  const texts = `JSON.stringify(${JSON.stringify(waits)}.map(i => document.getElementById(i)?.textContent ?? ''))`;
  let got = [];
  for (;;) {
    got = JSON.parse((await value(texts)) ?? '[]');
    if (opts.until ? await value(`!!(${opts.until})`) : (!waits.length || got.some((t) => t))) break;
    await new Promise((r) => setTimeout(r, 100));
  }
  if (opts.linger) {
    await new Promise((r) => setTimeout(r, opts.linger));
    got = JSON.parse((await value(texts)) ?? '[]');
  }
  waits.forEach((wid, k) => console.log(`${wid}: ${got[k]}`));
  if (opts.eval) console.log(`eval: ${await value(opts.eval)}`);
  if (opts.screenshot) {
    const { data } = await s('Page.captureScreenshot', { format: 'png' });
    writeFileSync(opts.screenshot, Buffer.from(data, 'base64'));
  }
  clearTimeout(timer);
  await send('Browser.close').catch(() => {});
  browser.kill();
  process.exit(0);
} catch (e) { fail(e.message); }
