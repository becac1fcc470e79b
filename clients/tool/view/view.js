// viwid view: the page. One EventSource on /events: a "snapshot" event (the
// whole bounded state; again after every reconnect) and then "update" events
// (what is new, at most --update-hz per second whatever the pose rate).
// Drawing is plain canvas, redrawn at most once per animation frame and only
// when something changed; trajectories are decimated to one point per pixel
// when drawn and thinned (older half to every other point) when stored, so
// hours of 100 Hz poses stay smooth.
'use strict';

const MAX_POINTS = 40000;   // per trajectory kept by the page
const MAX_RAYS_LIVE = 256;
const RAY_WINDOW_S = 1.0;   // rays drawn: the latest per AP within this of the shown time
const RAY_LENGTH_M = 40;

// A script error shows in the header (and in the DOM the browser test reads).
window.addEventListener('error', (e) => {
  document.getElementById('page-error').textContent = `page error: ${e.message}`;
});

const model = {
  mode: 'live', source: '', corrected: [], odometry: [], groundtruth: [], error: [],
  maps: [], rays: [], pose: null, mapToOdom: null, status: null,
  posesReceived: 0, updates: 0,
};
let view = null;           // {cx, cy, scale} once fitted; user pan/zoom keeps it
let userMoved = false;
let dirty = true;
let shownTime = null;      // recording: the slider's time; null: live (latest)
let playing = false;

const $ = (id) => document.getElementById(id);
const mapCanvas = $('map');
const errCanvas = $('error-plot');

// ---- the model ---------------------------------------------------------

function thin(arr) {
  if (arr.length <= MAX_POINTS) return arr;
  const half = arr.length >> 1;
  const kept = [];
  for (let i = 0; i < arr.length; ++i) if (i >= half || i % 2 === 0) kept.push(arr[i]);
  return kept;
}

// Points are [seq, t, x, y, yaw]; rays [seq, t, ap, x, y, angle, ambiguous];
// errors [seq, t, e]. Sequence numbers skip what the page already has (a
// reconnect's snapshot and an update may overlap).
function appendBySeq(arr, items) {
  const last = arr.length ? arr[arr.length - 1][0] : 0;
  for (const it of items) if (it[0] > last) arr.push(it);
  return thin(arr);
}

function onSnapshot(d) {
  model.mode = d.mode;
  model.source = d.source;
  model.corrected = d.corrected;
  model.odometry = d.odometry;
  model.groundtruth = d.groundtruth;
  model.error = d.error;
  model.maps = d.maps;
  model.rays = d.rays;
  model.pose = d.pose;
  model.mapToOdom = d.map_to_odom;
  model.status = d.status;
  model.posesReceived = d.poses_received;
  $('source').textContent = d.source;
  fillCounters();
  if (model.mode === 'recording') setUpSlider();
  if (!userMoved) view = null;
  dirty = true;
}

function onUpdate(d) {
  model.updates += 1;
  model.corrected = appendBySeq(model.corrected, d.corrected);
  model.odometry = appendBySeq(model.odometry, d.odometry);
  model.error = appendBySeq(model.error, d.error);
  if (d.maps.length) model.maps = [d.maps[d.maps.length - 1]];
  model.rays = appendBySeq(model.rays, d.rays);
  if (model.rays.length > MAX_RAYS_LIVE) model.rays = model.rays.slice(-MAX_RAYS_LIVE);
  model.pose = d.pose;
  model.mapToOdom = d.map_to_odom;
  if (d.status) model.status = d.status;
  model.posesReceived = d.poses_received;
  fillCounters();
  dirty = true;
}

// The counters also outside the drawing (which waits for an animation frame).
function fillCounters() {
  const m = model.maps.length ? model.maps[model.maps.length - 1] : null;
  $('poses-received').textContent = model.posesReceived;
  $('updates-received').textContent = model.updates;
  if (shownTime === null) {
    $('trajectory-points').textContent = model.corrected.length;
    $('ap-count').textContent = m ? m.aps.length : 0;
    $('aps-positioned').textContent = m ? m.aps.filter((a) => a.state !== 'buffering').length : 0;
  }
}

function connect() {
  const es = new EventSource('/events');
  es.addEventListener('open', () => { $('stream-state').textContent = 'open'; });
  es.addEventListener('error', () => { $('stream-state').textContent = 'reconnecting'; });
  es.addEventListener('snapshot', (e) => onSnapshot(JSON.parse(e.data)));
  es.addEventListener('update', (e) => onUpdate(JSON.parse(e.data)));
}

// ---- what is shown at the current time ------------------------------------

// Index of the last element with t <= time (arrays sorted by t at index tIdx).
function lastAtOrBefore(arr, time, tIdx) {
  let lo = 0, hi = arr.length - 1, best = -1;
  while (lo <= hi) {
    const mid = (lo + hi) >> 1;
    const t = tIdx === undefined ? arr[mid].t : arr[mid][tIdx];
    if (t <= time) { best = mid; lo = mid + 1; } else { hi = mid - 1; }
  }
  return best;
}

function currentTime() {
  if (shownTime !== null) return shownTime;
  const c = model.corrected;
  const tp = model.pose ? model.pose.t : -Infinity;
  return Math.max(tp, c.length ? c[c.length - 1][1] : -Infinity);
}

function shown() {
  const T = currentTime();
  const live = shownTime === null;
  const nC = live ? model.corrected.length : lastAtOrBefore(model.corrected, T, 1) + 1;
  const nO = live ? model.odometry.length : lastAtOrBefore(model.odometry, T, 1) + 1;
  const mi = live ? model.maps.length - 1 : lastAtOrBefore(model.maps, T);
  let pose = model.pose;
  if (!live && nC > 0) {
    const p = model.corrected[nC - 1];
    pose = {t: p[1], x: p[2], y: p[3], yaw: p[4], flags: null, num_aps: null};
  }
  // The latest ray per AP in (T - window, T].
  const rays = new Map();
  const ri = live ? model.rays.length - 1 : lastAtOrBefore(model.rays, T, 1);
  for (let i = ri; i >= 0; --i) {
    const r = model.rays[i];
    if (r[1] <= T - RAY_WINDOW_S) break;
    if (!rays.has(r[2])) rays.set(r[2], r);
  }
  return {T, nC, nO, map: mi >= 0 ? model.maps[mi] : null, pose, rays: [...rays.values()]};
}

// ---- drawing ---------------------------------------------------------------

function apColor(id) {
  let h = 0;
  for (let i = 0; i < id.length; ++i) h = (h * 31 + id.charCodeAt(i)) >>> 0;
  return `hsl(${h % 360}, 70%, 42%)`;
}

function bounds() {
  let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
  const grow = (x, y) => {
    if (x < x0) x0 = x; if (x > x1) x1 = x; if (y < y0) y0 = y; if (y > y1) y1 = y;
  };
  for (const arr of [model.corrected, model.odometry, model.groundtruth]) {
    for (const p of arr) grow(p[2], p[3]);
  }
  for (const m of model.maps) for (const a of m.aps) if (a.state !== 'buffering') grow(a.x, a.y);
  if (x0 === Infinity) { x0 = -5; y0 = -5; x1 = 5; y1 = 5; }
  return {x0, y0, x1, y1};
}

function fit(w, h) {
  const b = bounds();
  const sx = (b.x1 - b.x0) || 1, sy = (b.y1 - b.y0) || 1;
  return {cx: (b.x0 + b.x1) / 2, cy: (b.y0 + b.y1) / 2,
          scale: 0.9 * Math.min(w / sx, h / sy)};
}

function drawTrack(ctx, arr, n, toPx, color, width) {
  if (n < 2) return;
  ctx.strokeStyle = color;
  ctx.lineWidth = width;
  ctx.beginPath();
  let [lx, ly] = toPx(arr[0][2], arr[0][3]);
  ctx.moveTo(lx, ly);
  for (let i = 1; i < n; ++i) {
    const [px, py] = toPx(arr[i][2], arr[i][3]);
    // One point per pixel: hours of trajectory draw as fast as minutes.
    if (Math.abs(px - lx) < 1 && Math.abs(py - ly) < 1 && i !== n - 1) continue;
    ctx.lineTo(px, py);
    lx = px; ly = py;
  }
  ctx.stroke();
}

function drawGrid(ctx, w, h, toPx, scale) {
  const m0x = view.cx - w / 2 / scale, m1x = view.cx + w / 2 / scale;
  const m0y = view.cy - h / 2 / scale, m1y = view.cy + h / 2 / scale;
  for (const [step, color] of [[1, '#f0f1f3'], [10, '#d9dde2']]) {
    if (step * scale < 6) continue;
    ctx.strokeStyle = color;
    ctx.lineWidth = 1;
    ctx.beginPath();
    for (let x = Math.ceil(m0x / step) * step; x <= m1x; x += step) {
      const [px] = toPx(x, 0); ctx.moveTo(px, 0); ctx.lineTo(px, h);
    }
    for (let y = Math.ceil(m0y / step) * step; y <= m1y; y += step) {
      const [, py] = toPx(0, y); ctx.moveTo(0, py); ctx.lineTo(w, py);
    }
    ctx.stroke();
  }
}

// The 2-sigma ellipse of the x-y covariance [xx, xy, yy].
function ellipseOf(cov) {
  const [a, b, c] = cov;
  const mean = (a + c) / 2, d = Math.sqrt(((a - c) / 2) ** 2 + b * b);
  const l1 = Math.max(mean + d, 0), l2 = Math.max(mean - d, 0);
  return {r1: 2 * Math.sqrt(l1), r2: 2 * Math.sqrt(l2), angle: 0.5 * Math.atan2(2 * b, a - c)};
}

function draw() {
  const dpr = window.devicePixelRatio || 1;
  const w = mapCanvas.clientWidth, h = mapCanvas.clientHeight;
  if (mapCanvas.width !== Math.round(w * dpr) || mapCanvas.height !== Math.round(h * dpr)) {
    mapCanvas.width = Math.round(w * dpr);
    mapCanvas.height = Math.round(h * dpr);
  }
  const ctx = mapCanvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  if (!view || !userMoved) view = fit(w, h);
  const {cx, cy, scale} = view;
  const toPx = (x, y) => [w / 2 + (x - cx) * scale, h / 2 - (y - cy) * scale];
  drawGrid(ctx, w, h, toPx, scale);
  const s = shown();

  const nG = shownTime === null ? model.groundtruth.length
                                : lastAtOrBefore(model.groundtruth, s.T, 1) + 1;
  drawTrack(ctx, model.groundtruth, nG, toPx, '#2e7d32', 2);
  drawTrack(ctx, model.odometry, s.nO, toPx, '#ef6c00', 1.5);
  drawTrack(ctx, model.corrected, s.nC, toPx, '#1565c0', 2);

  // Bearing rays from the array.
  ctx.lineWidth = 1.2;
  for (const r of s.rays) {
    const [x0, y0] = toPx(r[3], r[4]);
    const [x1, y1] = toPx(r[3] + RAY_LENGTH_M * Math.cos(r[5]), r[4] + RAY_LENGTH_M * Math.sin(r[5]));
    ctx.strokeStyle = apColor(r[2]);
    ctx.setLineDash(r[6] ? [6, 4] : []);
    ctx.globalAlpha = 0.7;
    ctx.beginPath(); ctx.moveTo(x0, y0); ctx.lineTo(x1, y1); ctx.stroke();
  }
  ctx.setLineDash([]);
  ctx.globalAlpha = 1;

  // APs: 2-sigma ellipse, marker by state, id.
  if (s.map) {
    for (const a of s.map.aps) {
      if (a.state === 'buffering') continue;  // no position yet
      const [px, py] = toPx(a.x, a.y);
      const color = a.state === 'dormant' ? '#8d6e63' : '#c2185b';
      if (a.cov) {
        const e = ellipseOf(a.cov);
        ctx.strokeStyle = color;
        ctx.fillStyle = a.state === 'dormant' ? 'rgba(141,110,99,0.10)' : 'rgba(194,24,91,0.10)';
        ctx.lineWidth = 1.5;
        ctx.beginPath();
        ctx.ellipse(px, py, Math.max(e.r1 * scale, 1), Math.max(e.r2 * scale, 1), -e.angle, 0,
                    2 * Math.PI);
        ctx.fill(); ctx.stroke();
      }
      ctx.fillStyle = color;
      ctx.fillRect(px - 4, py - 4, 8, 8);
      ctx.strokeStyle = apColor(a.id);
      ctx.lineWidth = 2;
      ctx.strokeRect(px - 6, py - 6, 12, 12);
      ctx.fillStyle = '#1d2329';
      ctx.font = '12px system-ui, sans-serif';
      ctx.fillText(`${a.id} (${a.state})`, px + 9, py - 7);
    }
  }

  // The robot: a triangle pointing along its heading.
  if (s.pose) {
    const [px, py] = toPx(s.pose.x, s.pose.y);
    const yaw = -s.pose.yaw;  // canvas y points down
    ctx.save();
    ctx.translate(px, py);
    ctx.rotate(yaw);
    ctx.fillStyle = '#0d47a1';
    ctx.beginPath(); ctx.moveTo(12, 0); ctx.lineTo(-7, 7); ctx.lineTo(-4, 0); ctx.lineTo(-7, -7);
    ctx.closePath(); ctx.fill();
    ctx.restore();
  }
  drawErrorPlot(s.T);
  fillPanels(s);
}

// The median error of e[0..k], remembered: sorting on every frame would cost
// more than drawing the map.
let medianMemo = {key: '', value: 0};
function medianUpTo(e, k) {
  const key = `${k}:${e.length}:${e.length ? e[0][0] : 0}`;
  if (medianMemo.key !== key) {
    const sorted = e.slice(0, k + 1).map((p) => p[2]).sort((a, b) => a - b);
    medianMemo = {key, value: sorted[sorted.length >> 1]};
  }
  return medianMemo.value;
}

function drawErrorPlot(T) {
  const dpr = window.devicePixelRatio || 1;
  const w = errCanvas.clientWidth || 360, h = errCanvas.clientHeight || 120;
  if (errCanvas.width !== Math.round(w * dpr) || errCanvas.height !== Math.round(h * dpr)) {
    errCanvas.width = Math.round(w * dpr); errCanvas.height = Math.round(h * dpr);
  }
  const ctx = errCanvas.getContext('2d');
  ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
  ctx.clearRect(0, 0, w, h);
  const e = model.error;
  errCanvas.style.display = model.groundtruth.length ? '' : 'none';
  if (e.length < 2) {
    $('error-summary').textContent =
        model.groundtruth.length ? 'no matched poses yet'
                                 : 'no ground truth (viwid view R --groundtruth GT.tum)';
    return;
  }
  const t0 = e[0][1], t1 = e[e.length - 1][1];
  let emax = 0;
  for (const p of e) if (p[2] > emax) emax = p[2];
  emax = emax || 1;
  const X = (t) => 30 + (t - t0) / ((t1 - t0) || 1) * (w - 36);
  const Y = (v) => h - 14 - v / emax * (h - 22);
  ctx.strokeStyle = '#ccd'; ctx.beginPath(); ctx.moveTo(30, 6); ctx.lineTo(30, h - 14);
  ctx.lineTo(w - 6, h - 14); ctx.stroke();
  ctx.fillStyle = '#556'; ctx.font = '10px system-ui';
  ctx.fillText(`${emax.toFixed(2)} m`, 0, 12); ctx.fillText('0', 20, h - 14);
  ctx.fillText(`${t0.toFixed(0)} s`, 30, h - 2); ctx.fillText(`${t1.toFixed(0)} s`, w - 40, h - 2);
  ctx.strokeStyle = '#1565c0'; ctx.lineWidth = 1; ctx.beginPath();
  let lx = -1;
  for (let i = 0; i < e.length; ++i) {
    const x = X(e[i][1]);
    if (i && x - lx < 0.5) continue;
    if (i) ctx.lineTo(x, Y(e[i][2])); else ctx.moveTo(x, Y(e[i][2]));
    lx = x;
  }
  ctx.stroke();
  const k = lastAtOrBefore(e, T, 1);
  if (k >= 0) {
    ctx.strokeStyle = '#c62828'; ctx.beginPath(); ctx.moveTo(X(e[k][1]), 6);
    ctx.lineTo(X(e[k][1]), h - 14); ctx.stroke();
    const med = medianUpTo(e, k);
    $('error-summary').textContent =
        `at ${e[k][1].toFixed(1)} s: ${e[k][2].toFixed(2)} m; median so far ${med.toFixed(2)} m`;
  }
}

// ---- the panels --------------------------------------------------------------

function text(v, digits = 2) { return v === null || v === undefined ? '-' : Number(v).toFixed(digits); }

function row(cells, cls) {
  const tr = document.createElement('tr');
  if (cls) tr.className = cls;
  for (const c of cells) {
    const td = document.createElement('td');
    td.textContent = c;
    tr.appendChild(td);
  }
  return tr;
}

function fillPanels(s) {
  const aps = s.map ? s.map.aps : [];
  $('poses-received').textContent = model.posesReceived;
  $('trajectory-points').textContent = s.nC;
  $('ap-count').textContent = aps.length;
  $('aps-positioned').textContent = aps.filter((a) => a.state !== 'buffering').length;
  $('ray-count').textContent = s.rays.length;
  $('updates-received').textContent = model.updates;

  const pb = $('pose-table').tBodies[0];
  pb.replaceChildren();
  if (s.pose) {
    pb.appendChild(row(['time', `${text(s.pose.t, 2)} s`]));
    pb.appendChild(row(['x, y', `${text(s.pose.x)}, ${text(s.pose.y)} m`]));
    pb.appendChild(row(['heading', `${text(s.pose.yaw * 180 / Math.PI, 1)}°`]));
    if (s.pose.flags !== null) {
      const f = s.pose.flags;
      const names = [[1, 'initialized'], [2, 'wifi-corrected'], [4, 'extrapolated'],
                     [8, 'solver-degraded']].filter(([b]) => f & b).map(([, n]) => n);
      pb.appendChild(row(['flags', names.join(', ') || 'odometry only']));
      pb.appendChild(row(['latency', `${text(s.pose.latency_ms, 1)} ms`]));
    }
    if (model.mapToOdom && shownTime === null) {
      const m = model.mapToOdom;
      pb.appendChild(row(['map←odom', `${text(m.x)}, ${text(m.y)} m, ${text(m.yaw * 180 / Math.PI, 1)}°`]));
    }
  }

  const ab = $('ap-table').tBodies[0];
  ab.replaceChildren();
  const turns = {};
  const tc = model.status && model.status.turn_consistency;
  for (const f of (tc && tc.aps) || []) turns[f.ap_id] = f;
  for (const a of [...aps].sort((p, q) => (p.id < q.id ? -1 : 1))) {
    const e = a.cov ? ellipseOf(a.cov) : null;
    const placed = a.state !== 'buffering';
    const t = turns[a.id];
    const tr = row([a.id, a.state, placed ? text(a.x) : '-', placed ? text(a.y) : '-',
                    e && placed ? text(e.r1) : '-', a.accepted, a.gated,
                    t ? turnLabel(t.verdict) : '-'], a.state);
    if (a.accepted + a.gated > 0 && a.gated / (a.accepted + a.gated) > 0.3) {
      tr.cells[6].className = 'bad';  // a misbehaving AP: most of its bearings refused
    }
    if (t) {
      tr.cells[7].title = `${t.turns || 0} turns, median ratio ${text(t.median_ratio)} (1 = right)`;
      if (turnIsBad(t.verdict)) tr.cells[7].className = 'bad';
    }
    ab.appendChild(tr);
  }
  fillStatus();
}

// The turn self-check's verdicts (Status.turn_consistency), short.
function turnLabel(verdict) {
  return {consistent: 'ok', not_enough_turns: '–', moves_with_yaw: 'mirror',
          wrong_amount: 'amount', inconsistent: 'bad'}[verdict] || verdict || '-';
}
function turnIsBad(verdict) {
  return verdict === 'moves_with_yaw' || verdict === 'wrong_amount' || verdict === 'inconsistent';
}

function fillStatus() {
  const st = model.status;
  const el = $('status');
  if (!st) {
    el.textContent = model.mode === 'recording' ? 'a recording carries no status' : 'no status yet';
    return;
  }
  const dl = document.createElement('dl');
  const add = (k, v, bad) => {
    const dt = document.createElement('dt'); dt.textContent = k;
    const dd = document.createElement('dd'); dd.textContent = v;
    if (bad) dd.className = 'bad';
    dl.append(dt, dd);
  };
  const join = (m) => {
    const keys = Object.keys(m || {}).sort();
    return keys.length ? keys.map((k) => `${k} ${m[k]}`).join(', ') : '(none)';
  };
  const solve = st.solve || {};
  add('version', `${st.version || '?'}, up ${text(st.uptime_s, 1)} s`);
  add('received', join(st.received));
  add('rejected', join(st.rejected), Object.keys(st.rejected || {}).length > 0);
  add('dropped', join(st.dropped), Object.keys(st.dropped || {}).length > 0);
  add('queues', join(st.queue_depth));
  add('solves', `${solve.count || 0} (${solve.failures || 0} failed); ms median ` +
      `${text(solve.median_ms)}, p99 ${text(solve.p99_ms)}, max ${text(solve.max_ms)}`,
      Number(solve.failures || 0) > 0);
  add('window', `${st.window_keyframes || 0} keyframes over ${text(st.window_span_s, 1)} s`);
  add('APs', `${st.num_aps || 0} known, ${st.num_aps_active || 0} active`);
  if (st.checkpoint_error) add('checkpoint', st.checkpoint_error, true);
  if (st.peak_rss_bytes) add('peak RSS', `${text(st.peak_rss_bytes / 1048576, 1)} MB`);
  const c = st.counters || {};
  const gated = c['estimator/bearings_gated_total'], acc = c['estimator/bearings_accepted_total'];
  if (acc !== undefined) add('bearings', `${acc} accepted, ${gated || 0} gated`);
  const tc = st.turn_consistency;
  if (tc && tc.overall) {
    const v = tc.overall.verdict;
    add('turn check', `${v || '?'} (${tc.overall.turns || 0} turns)` +
        (tc.likely_cause ? `: ${tc.likely_cause}` : ''), turnIsBad(v));
  }
  el.replaceChildren(dl);
}

// ---- recording: the time slider ----------------------------------------------

function timeRange() {
  const c = model.corrected;
  return c.length ? [c[0][1], c[c.length - 1][1]] : [0, 0];
}

function setUpSlider() {
  $('timebar').hidden = false;
  const [t0, t1] = timeRange();
  const sl = $('slider');
  sl.max = 1000;
  sl.value = 1000;
  shownTime = t1;
  $('slider-time').textContent = `${t1.toFixed(1)} s`;
  sl.oninput = () => {
    shownTime = t0 + (t1 - t0) * sl.value / 1000;
    $('slider-time').textContent = `${shownTime.toFixed(1)} s`;
    dirty = true;
  };
  $('play').onclick = () => {
    playing = !playing;
    if (playing && Number(sl.value) >= 1000) { sl.value = 0; sl.oninput(); }
  };
}

let lastFrame = 0;
function frame(now) {
  if (playing) {
    const sl = $('slider');
    const [t0, t1] = timeRange();
    // 30x real time.
    const step = (now - lastFrame) / 1000 * 30 / ((t1 - t0) || 1) * 1000;
    sl.value = Math.min(1000, Number(sl.value) + Math.max(step, 0.01));
    sl.oninput();
    if (Number(sl.value) >= 1000) playing = false;
  }
  lastFrame = now;
  if (dirty) { dirty = false; draw(); }
  requestAnimationFrame(frame);
}

// ---- pan and zoom ----------------------------------------------------------------

mapCanvas.addEventListener('wheel', (e) => {
  e.preventDefault();
  if (!view) return;
  userMoved = true;
  view.scale *= Math.exp(-e.deltaY * 0.001);
  dirty = true;
}, {passive: false});
let drag = null;
mapCanvas.addEventListener('mousedown', (e) => { drag = [e.clientX, e.clientY]; });
window.addEventListener('mouseup', () => { drag = null; });
window.addEventListener('mousemove', (e) => {
  if (!drag || !view) return;
  userMoved = true;
  view.cx -= (e.clientX - drag[0]) / view.scale;
  view.cy += (e.clientY - drag[1]) / view.scale;
  drag = [e.clientX, e.clientY];
  dirty = true;
});
const refit = () => { userMoved = false; view = null; dirty = true; };
mapCanvas.addEventListener('dblclick', refit);
$('fit').addEventListener('click', refit);
window.addEventListener('resize', () => { dirty = true; });

connect();
requestAnimationFrame(frame);
