// The first screen of an .rrd in rerun's web viewer, as headless Chromium renders it (docs/rerun.md).
// node --experimental-websocket tools/rerun_screenshot.js CDP_PORT URL OUT_PREFIX INTERVAL_S TOTAL_S WIDTH HEIGHT
// Opens URL in the Chromium listening on CDP_PORT, sets the window size, and saves a PNG every
// INTERVAL_S seconds for TOTAL_S seconds (OUT_PREFIX_<n>_<seconds since the page was opened>s.png),
// printing whether each differs from the one before: the viewer has finished loading and drawing once
// the screenshots stop changing.
const [port, url, prefix, interval, total, W, H] = process.argv.slice(2);
const crypto = require('crypto');
const fs = require('fs');
(async () => {
  let targets;
  for (let i = 0; i < 100 && !targets; i++) {
    try { targets = await (await fetch(`http://127.0.0.1:${port}/json`)).json(); } catch (e) {
      await new Promise(r => setTimeout(r, 200));
    }
  }
  const ws = new WebSocket(targets.find(t => t.type === 'page').webSocketDebuggerUrl);
  let id = 0;
  const pending = {};
  ws.onmessage = (m) => { const d = JSON.parse(m.data); if (d.id && pending[d.id]) { pending[d.id](d); delete pending[d.id]; } };
  await new Promise(r => ws.onopen = r);
  const send = (method, params = {}) => new Promise(r => { const i = ++id; pending[i] = r; ws.send(JSON.stringify({ id: i, method, params })); });
  await send('Emulation.setDeviceMetricsOverride', { width: +W, height: +H, deviceScaleFactor: 1, mobile: false });
  const t0 = Date.now();
  await send('Page.navigate', { url });
  let last = '';
  for (let n = 0; (Date.now() - t0) / 1000 < +total; n++) {
    await new Promise(r => setTimeout(r, +interval * 1000));
    const s = await send('Page.captureScreenshot', { format: 'png' });
    const buf = Buffer.from(s.result.data, 'base64');
    const h = crypto.createHash('md5').update(buf).digest('hex').slice(0, 8);
    const t = ((Date.now() - t0) / 1000).toFixed(1);
    const f = `${prefix}_${String(n).padStart(3, '0')}_${t}s.png`;
    fs.writeFileSync(f, buf);
    console.log(t, h === last ? 'same' : 'changed', f);
    last = h;
  }
  ws.close();
  process.exit(0);
})();
