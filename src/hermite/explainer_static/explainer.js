/*
 * hermite explainer: the page's script.
 *
 * The page does no spline math. Every curve, sample, speed, length, error and car pose comes
 * from the server's JSON API (see the contract in the project notes); this file edits the
 * curve's points and tangents, sends them, and draws what comes back. The only math here is
 * drawing math: mapping curve units to pixels, plot axes, and the 3D view of section 06.
 *
 * Layout of this file:
 *   1. constants and shared state (window.explainer.state)
 *   2. requests: errors, "latest wins" channels, idle()
 *   3. drawing helpers: canvases, views, plots, arrows
 *   4. the hero editor
 *   5. sections 01-04 (basis, scrub, arc length, approximation)
 *   6. section 05, the race
 *   7. section 06, the car
 *   8. start-up and window.explainer
 */
'use strict';

(function () {
  // ---------------------------------------------------------------------------------------
  // 1. Constants and state
  // ---------------------------------------------------------------------------------------

  const PICK_RADIUS = 10;            // CSS px: how close a press must be to grab a marker
  const HANDLE_SCALE = 1 / 3;        // handles sit at P -/+ T/3 (Bezier handle places)
  const VELOCITY_SCALE = 1 / 3;      // velocity arrows drawn at the handles' scale
  const REFRESH_DELAY = 150;         // ms: debounce of the section refresh while dragging
  const RACE_LOG_MAX = 2000;
  const LATENCY_MAX = 5000;
  const VIEW_MARGIN = 36;            // px kept free around the hero curve when fitting

  const COLORS = {
    ink: '#0f172a',
    soft: '#475569',
    faint: '#94a3b8',
    grid: '#eef2f7',
    axis: '#cbd5e1',
    curve: '#0f172a',
    handle: '#ea580c',
    handleBroken: '#c026d3',
    velocity: '#0891b2',
    marker: '#e11d48',
    series: ['#2563eb', '#ea580c', '#16a34a', '#9333ea'],
    naive: '#2563eb',
    arclength: '#ea580c',
    car: [225, 29, 72],
  };
  const FONT = '12px system-ui, -apple-system, "Segoe UI", Roboto, "DejaVu Sans", sans-serif';

  /** Everything the browser tests read; plain and JSON-serialisable. */
  const state = {
    points: [],
    tangentsIn: [],
    tangentsOut: [],
    broken: [],
    closed: false,
    toggles: { points: true, handles: true, velocity: true },
    drawn: { points: 0, handles: 0, velocity: 0 },
    curve: { u: [], points: [] },
    scrub: { u: 0, segment: 0, localT: 0, point: null, velocity: null, speed: null },
    samples: 8,
    readouts: { length: null, chordLength: null, lengthError: null, distanceError: null },
    race: { playing: true, frame: 0, steps: 0 },
    car: { mode: 'rotation_minimizing', playing: true, frame: 0 },
    error: null,
    revision: 0,
    pending: 0,
  };
  const latencies = [];
  const raceLog = [];

  /** Server answers kept for redrawing (not part of the tested state). */
  const data = {
    limits: { max_points: 64, min_points: 2, min_samples: 1, max_samples: 128 },
    carModes: ['rotation_minimizing', 'up_vector'],
    curve: null,         // last /api/curve answer drawn
    basis: null,         // /api/basis
    arclength: null,     // last /api/arclength answer
    approximation: null, // last /api/approximation answer
    car: null,           // last /api/car answer
  };

  const $ = (id) => document.getElementById(id);

  /** The curve object C of the contract, from the state. */
  function curvePayload() {
    return {
      points: state.points.map((p) => [p[0], p[1]]),
      tangents_in: state.tangentsIn.map((t) => [t[0], t[1]]),
      tangents_out: state.tangentsOut.map((t) => [t[0], t[1]]),
      closed: state.closed,
    };
  }

  /** Segment count of the curve being edited (a count, not spline math). */
  function segmentCount() {
    const n = state.points.length;
    return state.closed ? n : n - 1;
  }

  // ---------------------------------------------------------------------------------------
  // 2. Requests
  // ---------------------------------------------------------------------------------------

  /**
   * Errors by source. A failed request records the server's message under its route's group;
   * a later success in the same group clears it, so an error stays up until the thing that
   * failed works again (a section refresh that succeeds does not hide a failed curve update).
   * The banner shows the most recent error still standing.
   */
  const errors = new Map();
  const ERROR_GROUPS = { '/api/insert': '/api/curve' }; // an insert is a curve edit

  function setError(group, message) {
    errors.delete(group);
    if (message) errors.set(group, message);
    const shown = errors.size ? Array.from(errors.values()).pop() : null;
    if (state.error === shown) return;
    state.error = shown;
    const banner = $('error');
    banner.textContent = shown || '';
    banner.hidden = !shown;
  }

  /**
   * One JSON request. Resolves to the answer, or to null after a failure; a failure sets
   * state.error to the server's message, a success clears its route's error. Never throws.
   */
  async function api(method, path, body) {
    const route = path.split('?')[0];
    const group = ERROR_GROUPS[route] || route;
    state.pending += 1;
    try {
      if (method === 'POST' && socket.ready) {
        const message = await viaSocket(route, body);
        if (message !== null) {
          if (message.status !== 200) {
            setError(group, typeof message.error === 'string'
              ? message.error : `${path} failed (status ${message.status})`);
            return null;
          }
          setError(group, null);
          return message.answer;
        }
        // the socket closed under the request: ask again by fetch
      }
      const init = { method, cache: 'no-store', headers: {} };
      if (body !== undefined) {
        init.headers['Content-Type'] = 'application/json';
        init.body = JSON.stringify(body);
      }
      const response = await fetch(path, init);
      let payload = null;
      try {
        payload = await response.json();
      } catch (_) {
        payload = null;
      }
      if (!response.ok) {
        const message = payload && typeof payload.error === 'string'
          ? payload.error
          : `${method} ${path} failed (HTTP ${response.status})`;
        setError(group, message);
        return null;
      }
      if (payload === null || typeof payload !== 'object') {
        setError(group, `${method} ${path}: the answer is not JSON`);
        return null;
      }
      setError(group, null);
      return payload;
    } catch (err) {
      setError(group, `${method} ${path}: ${err && err.message ? err.message : err} (is the server running?)`);
      return null;
    } finally {
      state.pending -= 1;
      checkIdleSoon();
    }
  }

  /*
   * One WebSocket (/api/ws) carries the POST routes when it is open: in Chromium a round trip
   * costs about 0.4 ms that way against about 4 ms for a fetch, most of a drag step's budget.
   * Messages are {id, route, body}; answers {id, status, answer} or {id, status, error}.
   * If it cannot open, or closes, requests go by fetch; it is reopened on the next edit.
   */
  const socket = { ws: null, ready: false, opening: false, next: 1, waiting: new Map() };

  function openSocket() {
    if (socket.ready || socket.opening) return;
    let ws;
    try {
      ws = new WebSocket(`ws://${location.host}/api/ws`);
    } catch (_) {
      return;
    }
    socket.opening = true;
    ws.onopen = () => {
      socket.ws = ws;
      socket.ready = true;
      socket.opening = false;
    };
    ws.onmessage = (event) => {
      let message;
      try {
        message = JSON.parse(event.data);
      } catch (_) {
        return;
      }
      const done = socket.waiting.get(message.id);
      if (done) {
        socket.waiting.delete(message.id);
        done(message);
      }
    };
    ws.onclose = () => {
      socket.ws = null;
      socket.ready = false;
      socket.opening = false;
      for (const done of socket.waiting.values()) done(null);
      socket.waiting.clear();
    };
  }

  /** Send one request over the socket; resolves to the answer message, or null if it closed. */
  function viaSocket(route, body) {
    const id = socket.next++;
    return new Promise((resolve) => {
      socket.waiting.set(id, resolve);
      try {
        socket.ws.send(JSON.stringify({ id, route, body }));
      } catch (_) {
        socket.waiting.delete(id);
        resolve(null);
      }
    });
  }

  const channels = [];

  /**
   * A "latest wins" request channel: at most one request in flight; calls made meanwhile
   * collapse into one more run, which reads the state afresh when it starts.
   * `run` is an async function that builds, sends and handles one request.
   */
  function channel(run) {
    let busy = false;
    let again = false;
    const kick = async () => {
      if (busy) {
        again = true;
        return;
      }
      busy = true;
      try {
        do {
          again = false;
          try {
            await run();
          } catch (err) {
            console.error(err); // a drawing bug must not wedge the channel
          }
        } while (again);
      } finally {
        busy = false;
        if (kick.onDone) kick.onDone();
        checkIdleSoon();
      }
    };
    kick.busy = () => busy || again;
    channels.push(kick);
    return kick;
  }

  let booting = true;
  let refreshTimer = null;
  let refreshAfterCurve = false;
  let idleWaiters = [];
  let idleCheckTimer = null;

  function busy() {
    return booting || state.pending > 0 || refreshTimer !== null || refreshAfterCurve ||
      channels.some((c) => c.busy());
  }

  /** Resolve idle() waiters once nothing is in flight or scheduled (checked after a tick, so
   *  that work a finished request schedules is seen first). */
  function checkIdleSoon() {
    if (!idleWaiters.length || idleCheckTimer !== null) return;
    idleCheckTimer = setTimeout(() => {
      idleCheckTimer = null;
      if (busy()) return;
      const waiters = idleWaiters;
      idleWaiters = [];
      waiters.forEach((resolve) => resolve());
    }, 0);
  }

  function idle() {
    return new Promise((resolve) => {
      idleWaiters.push(resolve);
      checkIdleSoon();
    });
  }

  // ---------------------------------------------------------------------------------------
  // 3. Drawing helpers
  // ---------------------------------------------------------------------------------------

  /** A canvas whose backing store follows its CSS size times devicePixelRatio. */
  const surfaces = new Map();

  function surface(id, redraw) {
    const canvas = $(id);
    const s = { canvas, ctx: canvas.getContext('2d'), w: canvas.clientWidth, h: canvas.clientHeight,
      dpr: window.devicePixelRatio || 1, redraw };
    surfaces.set(canvas, s);
    resizeObserver.observe(canvas);
    return s;
  }

  const resizeObserver = new ResizeObserver((entries) => {
    for (const entry of entries) {
      const s = surfaces.get(entry.target);
      if (!s) continue;
      const w = entry.contentRect.width;
      const h = entry.contentRect.height;
      const dpr = window.devicePixelRatio || 1;
      if (w === s.w && h === s.h && dpr === s.dpr && s.canvas.width === Math.round(w * dpr)) continue;
      s.w = w;
      s.h = h;
      s.dpr = dpr;
      if (s.redraw) s.redraw(true);
    }
  });

  /** Size the backing store, set the CSS-pixel transform and clear; returns the context. */
  function begin(s) {
    const dpr = window.devicePixelRatio || 1;
    s.dpr = dpr;
    const bw = Math.max(1, Math.round(s.w * dpr));
    const bh = Math.max(1, Math.round(s.h * dpr));
    if (s.canvas.width !== bw || s.canvas.height !== bh) {
      s.canvas.width = bw;
      s.canvas.height = bh;
    }
    const ctx = s.ctx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.clearRect(0, 0, bw, bh);
    ctx.setTransform(dpr, 0, 0, dpr, 0, 0);
    return ctx;
  }

  /** An offscreen canvas the size of surface s, with the same CSS-pixel transform. */
  function offscreenFor(s) {
    const c = document.createElement('canvas');
    c.width = Math.max(1, Math.round(s.w * s.dpr));
    c.height = Math.max(1, Math.round(s.h * s.dpr));
    const ctx = c.getContext('2d');
    ctx.setTransform(s.dpr, 0, 0, s.dpr, 0, 0);
    return { canvas: c, ctx };
  }

  /** Copy an offscreen canvas 1:1 onto a surface. */
  function blit(s, off) {
    const ctx = s.ctx;
    ctx.setTransform(1, 0, 0, 1, 0, 0);
    ctx.drawImage(off.canvas, 0, 0);
    ctx.setTransform(s.dpr, 0, 0, s.dpr, 0, 0);
  }

  function placeholder(ctx, s, text) {
    ctx.fillStyle = COLORS.faint;
    ctx.font = FONT;
    ctx.textAlign = 'center';
    ctx.textBaseline = 'middle';
    ctx.fillText(text, s.w / 2, s.h / 2);
  }

  /** Bounding box [xmin, ymin, xmax, ymax] of lists of [x, y] points. */
  function bbox(...lists) {
    let x0 = Infinity, y0 = Infinity, x1 = -Infinity, y1 = -Infinity;
    for (const list of lists) {
      for (const p of list) {
        if (p[0] < x0) x0 = p[0];
        if (p[0] > x1) x1 = p[0];
        if (p[1] < y0) y0 = p[1];
        if (p[1] > y1) y1 = p[1];
      }
    }
    return [x0, y0, x1, y1];
  }

  /**
   * A 2D view mapping curve units to CSS pixels: equal scale on both axes, y up, the box
   * centred in a w x h canvas with `margin` pixels free around it.
   */
  function fitView(box, w, h, margin) {
    const bw = Math.max(box[2] - box[0], 1e-9);
    const bh = Math.max(box[3] - box[1], 1e-9);
    let scale = Math.min((w - 2 * margin) / bw, (h - 2 * margin) / bh);
    if (!Number.isFinite(scale) || scale <= 0) scale = 1;
    const cx = (box[0] + box[2]) / 2;
    const cy = (box[1] + box[3]) / 2;
    return makeView(scale, w / 2 - cx * scale, h / 2 + cy * scale);
  }

  function makeView(scale, ox, oy) {
    return {
      scale, ox, oy,
      X: (x) => ox + x * scale,
      Y: (y) => oy - y * scale,
      toCurve: (px, py) => [(px - ox) / scale, (oy - py) / scale],
    };
  }

  function polyline(ctx, view, pts, count) {
    const n = count === undefined ? pts.length : count;
    if (n < 1) return;
    ctx.beginPath();
    ctx.moveTo(view.X(pts[0][0]), view.Y(pts[0][1]));
    for (let i = 1; i < n; i++) ctx.lineTo(view.X(pts[i][0]), view.Y(pts[i][1]));
  }

  function dot(ctx, x, y, r, fill, stroke, lineWidth) {
    ctx.beginPath();
    ctx.arc(x, y, r, 0, 2 * Math.PI);
    if (fill) {
      ctx.fillStyle = fill;
      ctx.fill();
    }
    if (stroke) {
      ctx.strokeStyle = stroke;
      ctx.lineWidth = lineWidth || 1.5;
      ctx.stroke();
    }
  }

  function arrow(ctx, x0, y0, x1, y1, color, width) {
    const dx = x1 - x0, dy = y1 - y0;
    const len = Math.hypot(dx, dy);
    ctx.strokeStyle = color;
    ctx.fillStyle = color;
    ctx.lineWidth = width || 2;
    ctx.lineCap = 'round';
    if (len < 0.5) return;
    const head = Math.min(9, len * 0.45);
    const ux = dx / len, uy = dy / len;
    ctx.beginPath();
    ctx.moveTo(x0, y0);
    ctx.lineTo(x1 - ux * head * 0.6, y1 - uy * head * 0.6);
    ctx.stroke();
    ctx.beginPath();
    ctx.moveTo(x1, y1);
    ctx.lineTo(x1 - ux * head - uy * head * 0.45, y1 - uy * head + ux * head * 0.45);
    ctx.lineTo(x1 - ux * head + uy * head * 0.45, y1 - uy * head - ux * head * 0.45);
    ctx.closePath();
    ctx.fill();
  }

  /** A "nice" tick step (1, 2 or 5 times a power of ten) for about `count` ticks. */
  function niceStep(span, count) {
    const raw = span / Math.max(count, 1);
    const mag = Math.pow(10, Math.floor(Math.log10(raw)));
    const norm = raw / mag;
    return (norm < 1.5 ? 1 : norm < 3 ? 2 : norm < 7 ? 5 : 10) * mag;
  }

  function linearTicks(lo, hi, count) {
    if (!(hi > lo)) return [lo];
    const step = niceStep(hi - lo, count);
    const ticks = [];
    for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) {
      ticks.push(Math.abs(v) < step * 1e-9 ? 0 : v);
    }
    return ticks;
  }

  const SUPERSCRIPT = { '-': '⁻', 0: '⁰', 1: '¹', 2: '²', 3: '³', 4: '⁴', 5: '⁵', 6: '⁶', 7: '⁷', 8: '⁸', 9: '⁹' };

  function powerOfTen(k) {
    return '10' + String(k).split('').map((c) => SUPERSCRIPT[c] || c).join('');
  }

  function tickLabel(v, step) {
    if (v === 0) return '0';
    const digits = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
    return Math.abs(v) >= 1e4 || Math.abs(v) < 1e-3 ? v.toExponential(0) : v.toFixed(Math.min(digits, 6));
  }

  /**
   * A plot frame: axes, ticks and labels for a w x h area, and X/Y maps from data to pixels.
   * o = {x: [lo, hi], y: [lo, hi], logX, logY, xTicks, xLabel, yLabel, margin}
   */
  function plotFrame(w, h, o) {
    const m = Object.assign({ l: 50, r: 14, t: o.yLabel ? 24 : 12, b: 32 }, o.margin || {});
    const fx = o.logX ? Math.log10 : (v) => v;
    const fy = o.logY ? Math.log10 : (v) => v;
    const x0 = fx(o.x[0]), x1 = fx(o.x[1]);
    const y0 = fy(o.y[0]), y1 = fy(o.y[1]);
    const pw = Math.max(w - m.l - m.r, 1), ph = Math.max(h - m.t - m.b, 1);
    const X = (v) => m.l + ((fx(v) - x0) / (x1 - x0 || 1)) * pw;
    const Y = (v) => m.t + ph - ((fy(v) - y0) / (y1 - y0 || 1)) * ph;

    function axes(ctx) {
      ctx.save();
      ctx.font = FONT;
      ctx.lineWidth = 1;
      // vertical grid and x tick labels
      let xt;
      if (o.xTicks) xt = o.xTicks.map((v) => [v, String(v)]);
      else if (o.logX) xt = decades(o.x).map((k) => [Math.pow(10, k), powerOfTen(k)]);
      else {
        const step = niceStep(o.x[1] - o.x[0], Math.max(2, Math.round(pw / 80)));
        xt = linearTicks(o.x[0], o.x[1], Math.max(2, Math.round(pw / 80))).map((v) => [v, tickLabel(v, step)]);
      }
      ctx.textAlign = 'center';
      ctx.textBaseline = 'top';
      for (const [v, label] of xt) {
        const px = Math.round(X(v)) + 0.5;
        ctx.strokeStyle = COLORS.grid;
        ctx.beginPath();
        ctx.moveTo(px, m.t);
        ctx.lineTo(px, m.t + ph);
        ctx.stroke();
        ctx.fillStyle = COLORS.soft;
        ctx.fillText(label, px, m.t + ph + 5);
      }
      // horizontal grid and y tick labels
      let yt;
      if (o.logY) yt = decades(o.y).map((k) => [Math.pow(10, k), powerOfTen(k)]);
      else {
        const n = Math.max(2, Math.round(ph / 45));
        const step = niceStep(o.y[1] - o.y[0], n);
        yt = linearTicks(o.y[0], o.y[1], n).map((v) => [v, tickLabel(v, step)]);
      }
      ctx.textAlign = 'right';
      ctx.textBaseline = 'middle';
      for (const [v, label] of yt) {
        const py = Math.round(Y(v)) + 0.5;
        ctx.strokeStyle = v === 0 && !o.logY ? COLORS.axis : COLORS.grid;
        ctx.beginPath();
        ctx.moveTo(m.l, py);
        ctx.lineTo(m.l + pw, py);
        ctx.stroke();
        ctx.fillStyle = COLORS.soft;
        ctx.fillText(label, m.l - 6, py);
      }
      // frame
      ctx.strokeStyle = COLORS.axis;
      ctx.strokeRect(m.l + 0.5, m.t + 0.5, pw - 1, ph - 1);
      // axis labels
      ctx.fillStyle = COLORS.soft;
      if (o.xLabel) {
        ctx.textAlign = 'right';
        ctx.textBaseline = 'bottom';
        ctx.fillText(o.xLabel, m.l + pw, h - 1);
      }
      if (o.yLabel) {  // above the plot area, clear of the data
        ctx.textAlign = 'left';
        ctx.textBaseline = 'bottom';
        ctx.fillStyle = COLORS.ink;
        ctx.fillText(o.yLabel, m.l, m.t - 5);
      }
      ctx.restore();
    }

    /** Stroke a series (xs, ys), optionally only its first `count` entries. */
    function line(ctx, xs, ys, color, width, count) {
      const n = count === undefined ? Math.min(xs.length, ys.length) : count;
      if (n < 1) return;
      ctx.save();
      ctx.beginPath();
      ctx.rect(m.l, m.t - 2, pw, ph + 4);
      ctx.clip();
      ctx.strokeStyle = color;
      ctx.lineWidth = width || 2;
      ctx.lineJoin = 'round';
      ctx.beginPath();
      ctx.moveTo(X(xs[0]), Y(ys[0]));
      for (let i = 1; i < n; i++) ctx.lineTo(X(xs[i]), Y(ys[i]));
      ctx.stroke();
      ctx.restore();
    }

    function vline(ctx, v, color, width, dash) {
      ctx.save();
      ctx.strokeStyle = color;
      ctx.lineWidth = width || 1.5;
      if (dash) ctx.setLineDash(dash);
      ctx.beginPath();
      ctx.moveTo(X(v), m.t);
      ctx.lineTo(X(v), m.t + ph);
      ctx.stroke();
      ctx.restore();
    }

    return { X, Y, axes, line, vline, m, pw, ph };
  }

  /** Integer decades k with 10^k inside [lo, hi] (at least the two around the range). */
  function decades(range) {
    const a = Math.floor(Math.log10(range[0]) + 1e-9);
    const b = Math.ceil(Math.log10(range[1]) - 1e-9);
    const out = [];
    const stride = Math.max(1, Math.ceil((b - a) / 7));
    for (let k = a; k <= b; k += stride) {
      if (Math.pow(10, k) >= range[0] * 0.999 && Math.pow(10, k) <= range[1] * 1.001) out.push(k);
    }
    return out;
  }

  /** Data range of several arrays, padded by `pad` of the span. */
  function range(arrays, pad) {
    let lo = Infinity, hi = -Infinity;
    for (const arr of arrays) {
      for (const v of arr) {
        if (v < lo) lo = v;
        if (v > hi) hi = v;
      }
    }
    if (!Number.isFinite(lo)) return [0, 1];
    if (hi - lo < 1e-12) {
      lo -= 0.5;
      hi += 0.5;
    }
    const p = (hi - lo) * (pad || 0);
    return [lo - p, hi + p];
  }

  const fmt3 = (v) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toExponential(2));
  const fmtLen = (v) => (v === null || v === undefined || !Number.isFinite(v) ? '–' : v.toPrecision(6));
  const fmtNum = (v) => (Math.abs(v) < 5e-4 ? '0.000' : v.toFixed(3));
  const fmtVec = (p) => (p ? `(${fmtNum(p[0])}, ${fmtNum(p[1])})` : '–');

  /** Draw the last /api/curve polyline in a view, as the grey "track" of sections 02-05. */
  function drawCurveBackdrop(ctx, view, color, width) {
    const pts = state.curve.points;
    if (pts.length < 2) return;
    ctx.strokeStyle = color || '#cbd5e1';
    ctx.lineWidth = width || 3;
    ctx.lineJoin = 'round';
    ctx.lineCap = 'round';
    polyline(ctx, view, pts);
    ctx.stroke();
  }

  /** A view fitting the last curve (and any extra points) into surface s. */
  function curveViewFor(s, extra) {
    const lists = [state.curve.points];
    if (extra) lists.push(extra);
    return fitView(bbox(...lists), s.w, s.h, 24);
  }

  // ---------------------------------------------------------------------------------------
  // 4. The hero editor
  // ---------------------------------------------------------------------------------------

  const hero = {
    s: null,
    view: null,       // fitted once, then kept stable (see maybeRefit)
    drag: null,       // {kind, index, dx, dy, moved, pointerId}
    hover: null,      // marker under the mouse when not dragging
    moveTime: null,   // performance.now() of the oldest pointermove not yet drawn from the server
  };

  /** Markers drawn on the hero canvas, in canvas CSS pixels: points first, then handles. */
  function heroMarkers() {
    const out = [];
    const v = hero.view;
    if (!v) return out;
    const n = state.points.length;
    if (state.toggles.points) {
      for (let i = 0; i < n; i++) {
        const p = state.points[i];
        out.push({ kind: 'point', index: i, x: v.X(p[0]), y: v.Y(p[1]) });
      }
    }
    if (state.toggles.handles) {
      for (let i = 0; i < n; i++) {
        const p = state.points[i];
        if (state.closed || i > 0) {
          const t = state.tangentsIn[i];
          out.push({ kind: 'in', index: i, x: v.X(p[0] - t[0] * HANDLE_SCALE), y: v.Y(p[1] - t[1] * HANDLE_SCALE) });
        }
        if (state.closed || i < n - 1) {
          const t = state.tangentsOut[i];
          out.push({ kind: 'out', index: i, x: v.X(p[0] + t[0] * HANDLE_SCALE), y: v.Y(p[1] + t[1] * HANDLE_SCALE) });
        }
      }
    }
    return out;
  }

  /** The nearest drawn marker within PICK_RADIUS of (x, y) canvas px; ties go to points. */
  function pick(x, y) {
    let best = null;
    let bestD = PICK_RADIUS;
    for (const m of heroMarkers()) {
      const d = Math.hypot(m.x - x, m.y - y);
      if (d < bestD || (best === null && d <= bestD)) {
        best = m;
        bestD = d;
      }
    }
    return best;
  }

  /** handles(): the drawn markers in client pixels, what page.mouse.move(x, y) needs; so that
   *  those pixels are on screen, the editor is first scrolled into view if it is not. */
  function handles() {
    const canvas = hero.s.canvas;
    let rect = canvas.getBoundingClientRect();
    if (rect.top < 0 || rect.bottom > window.innerHeight) {
      canvas.scrollIntoView({ block: 'nearest', behavior: 'instant' });
      rect = canvas.getBoundingClientRect();
    }
    return heroMarkers().map((m) => ({ kind: m.kind, index: m.index, x: rect.left + m.x, y: rect.top + m.y }));
  }

  function sameMarker(a, b) {
    return a && b && a.kind === b.kind && a.index === b.index;
  }

  /** Redraw the hero canvas from the state and the last /api/curve answer. */
  function drawHero() {
    const s = hero.s;
    const ctx = begin(s);
    const drawn = { points: 0, handles: 0, velocity: 0 };
    const v = hero.view;
    if (!v) {
      placeholder(ctx, s, 'loading the curve…');
      state.drawn = drawn;
      return;
    }
    drawUnitGrid(ctx, s, v);

    // the curve, exactly as the server sampled it
    const pts = state.curve.points;
    if (pts.length > 1) {
      ctx.strokeStyle = COLORS.curve;
      ctx.lineWidth = 3;
      ctx.lineJoin = 'round';
      ctx.lineCap = 'round';
      polyline(ctx, v, pts);
      ctx.stroke();
    }

    // velocity vectors P'(u), 4 per segment, at a third of their length
    if (state.toggles.velocity && data.curve) {
      const at = data.curve.velocity.at;
      const vec = data.curve.velocity.vector;
      for (let i = 0; i < at.length; i++) {
        const x0 = v.X(at[i][0]), y0 = v.Y(at[i][1]);
        const x1 = v.X(at[i][0] + vec[i][0] * VELOCITY_SCALE), y1 = v.Y(at[i][1] + vec[i][1] * VELOCITY_SCALE);
        arrow(ctx, x0, y0, x1, y1, COLORS.velocity, 1.8);
        drawn.velocity += 1;
      }
    }

    const markers = heroMarkers();
    const active = hero.drag || hero.hover;

    // tangent handles: a line from the point to each handle, and a round knob
    if (state.toggles.handles) {
      for (const m of markers) {
        if (m.kind === 'point') continue;
        const p = state.points[m.index];
        const color = state.broken[m.index] ? COLORS.handleBroken : COLORS.handle;
        ctx.strokeStyle = color;
        ctx.lineWidth = 1.5;
        ctx.setLineDash(state.broken[m.index] ? [4, 3] : []);
        ctx.beginPath();
        ctx.moveTo(v.X(p[0]), v.Y(p[1]));
        ctx.lineTo(m.x, m.y);
        ctx.stroke();
        ctx.setLineDash([]);
      }
      for (const m of markers) {
        if (m.kind === 'point') continue;
        const color = state.broken[m.index] ? COLORS.handleBroken : COLORS.handle;
        const r = sameMarker(m, active) ? 7 : 5;
        dot(ctx, m.x, m.y, r, '#fff', color, 2);
        drawn.handles += 1;
      }
    }

    // control points
    if (state.toggles.points) {
      for (const m of markers) {
        if (m.kind !== 'point') continue;
        const on = sameMarker(m, active);
        dot(ctx, m.x, m.y, on ? 8 : 6.5, on ? COLORS.ink : '#fff', COLORS.ink, 2.2);
        drawn.points += 1;
      }
    }
    state.drawn = drawn;
  }

  /** Faint grid lines at round curve units, so the view's scale shows. */
  function drawUnitGrid(ctx, s, v) {
    const step = niceStep(s.w / v.scale, 12);
    const [x0, y1] = v.toCurve(0, 0);
    const [x1, y0] = v.toCurve(s.w, s.h);
    ctx.lineWidth = 1;
    for (let x = Math.ceil(x0 / step) * step; x <= x1; x += step) {
      ctx.strokeStyle = Math.abs(x) < step / 2 ? '#dbe3ee' : COLORS.grid;
      const px = Math.round(v.X(x)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(px, 0);
      ctx.lineTo(px, s.h);
      ctx.stroke();
    }
    for (let y = Math.ceil(y0 / step) * step; y <= y1; y += step) {
      ctx.strokeStyle = Math.abs(y) < step / 2 ? '#dbe3ee' : COLORS.grid;
      const py = Math.round(v.Y(y)) + 0.5;
      ctx.beginPath();
      ctx.moveTo(0, py);
      ctx.lineTo(s.w, py);
      ctx.stroke();
    }
  }

  /** Fit the view to the last answer's bounds (curve, points and handles). */
  function refit() {
    if (!data.curve) return;
    hero.view = fitView(data.curve.bounds, hero.s.w, hero.s.h, VIEW_MARGIN);
  }

  /** Refit only if something drawn has left the canvas, and never during a drag. */
  function maybeRefit() {
    if (hero.drag || !data.curve) return false;
    if (!hero.view) {
      refit();
      return true;
    }
    const b = data.curve.bounds;
    const v = hero.view;
    const inset = 4;
    const inside = v.X(b[0]) >= inset && v.X(b[2]) <= hero.s.w - inset &&
      v.Y(b[3]) >= inset && v.Y(b[1]) <= hero.s.h - inset;
    if (inside) return false;
    refit();
    return true;
  }

  /** /api/curve, latest wins: send the current curve, draw the answer, record the latency. */
  const curveChannel = channel(async () => {
    const t0 = hero.moveTime;
    hero.moveTime = null;
    const answer = await api('POST', '/api/curve', { curve: curvePayload() });
    if (!answer) return;
    data.curve = answer;
    state.curve = { u: answer.u, points: answer.points };
    updateScrubRange(answer.n_segments);
    maybeRefit();
    drawHero();
    state.revision += 1;
    if (t0 !== null) {
      latencies.push(performance.now() - t0);
      if (latencies.length > LATENCY_MAX) latencies.shift();
    }
  });
  curveChannel.onDone = () => {
    // sections wait for the hero's curve, so that their canvases draw the same curve
    if (refreshAfterCurve) {
      refreshAfterCurve = false;
      refreshSections();
    }
  };

  /** The curve changed: redraw the hero now (markers move at once), ask for the new curve,
   *  and refresh sections 02-05 (debounced, or at once when `now`). */
  function curveChanged(now) {
    openSocket();
    clampScrub();
    drawHero();
    curveChannel();
    if (now) refreshSections();
    else scheduleRefresh();
  }

  function status(text) {
    $('hero-status').textContent = text || '';
  }

  function canvasXY(e) {
    const rect = hero.s.canvas.getBoundingClientRect();
    return [e.clientX - rect.left, e.clientY - rect.top];
  }

  function onHeroPointerDown(e) {
    if (e.button !== 0 || !hero.view) return;
    const [x, y] = canvasXY(e);
    const m = pick(x, y);
    if (!m) return;
    e.preventDefault();
    hero.s.canvas.setPointerCapture(e.pointerId);
    hero.drag = { kind: m.kind, index: m.index, dx: m.x - x, dy: m.y - y, moved: false, pointerId: e.pointerId };
    if (m.kind !== 'point' && (e.altKey || e.shiftKey)) state.broken[m.index] = true;
    hero.hover = null;
    drawHero();
  }

  function onHeroPointerMove(e) {
    const t0 = performance.now();
    if (!hero.view) return;
    const [x, y] = canvasXY(e);
    const drag = hero.drag;
    if (!drag) {
      const m = pick(x, y);
      if (!sameMarker(m, hero.hover) && !(m === null && hero.hover === null)) {
        hero.hover = m;
        hero.s.canvas.style.cursor = m ? (m.kind === 'point' ? 'move' : 'grab') : 'default';
        drawHero();
      }
      return;
    }
    if (e.pointerId !== drag.pointerId) return;
    const q = hero.view.toCurve(x + drag.dx, y + drag.dy);
    const i = drag.index;
    const p = state.points[i];
    if (drag.kind === 'point') {
      state.points[i] = q;
    } else {
      // the handle sits at P + T/3 ("out") or P - T/3 ("in")
      const sign = drag.kind === 'out' ? 1 : -1;
      const t = [sign * (q[0] - p[0]) / HANDLE_SCALE, sign * (q[1] - p[1]) / HANDLE_SCALE];
      if (drag.kind === 'out') state.tangentsOut[i] = t;
      else state.tangentsIn[i] = t;
      if (!state.broken[i]) {
        if (drag.kind === 'out') state.tangentsIn[i] = [t[0], t[1]];
        else state.tangentsOut[i] = [t[0], t[1]];
      }
    }
    if (!drag.moved) status('');
    drag.moved = true;
    if (hero.moveTime === null) hero.moveTime = t0;
    curveChanged(false);
  }

  function onHeroPointerUp(e) {
    const drag = hero.drag;
    if (!drag || e.pointerId !== drag.pointerId) return;
    hero.drag = null;
    if (hero.s.canvas.hasPointerCapture(e.pointerId)) hero.s.canvas.releasePointerCapture(e.pointerId);
    if (drag.moved) {
      refreshSections();
      if (maybeRefit()) drawHero();
    }
    const [x, y] = canvasXY(e);
    hero.hover = pick(x, y);
    drawHero();
  }

  function onHeroDoubleClick(e) {
    if (!hero.view) return;
    const [x, y] = canvasXY(e);
    const m = pick(x, y);
    if (m && m.kind !== 'point') relink(m);
    else if (!m) insertAt(x, y);
  }

  /** Re-link a point's handles: in := out (for the last point of an open curve, whose only
   *  drawn handle is "in", out := in, so the visible handle keeps its place). */
  function relink(m) {
    const i = m.index;
    const lastOpen = !state.closed && i === state.points.length - 1;
    if (lastOpen) state.tangentsOut[i] = state.tangentsIn[i].slice();
    else state.tangentsIn[i] = state.tangentsOut[i].slice();
    state.broken[i] = false;
    status('the two handles are linked again');
    curveChanged(true);
  }

  /** Double-click on empty canvas: the server decides where the new point belongs. */
  async function insertAt(x, y) {
    if (state.points.length >= data.limits.max_points) {
      status(`at most ${data.limits.max_points} points`);
      return;
    }
    const at = hero.view.toCurve(x, y);
    const radius = PICK_RADIUS / hero.view.scale;
    const answer = await api('POST', '/api/insert', { curve: curvePayload(), at, radius });
    if (!answer) return;
    if (answer.index === null || answer.index === undefined) {
      status(answer.reason || 'no point added');
      return;
    }
    const c = answer.curve;
    const k = answer.index;
    const old = state.broken;
    state.points = c.points;
    state.tangentsIn = c.tangents_in;
    state.tangentsOut = c.tangents_out;
    state.closed = !!c.closed;
    state.broken = c.points.map((_, i) => {
      if (i < k) return !!old[i];
      if (i > k) return !!old[i - 1];
      return c.tangents_in[i][0] !== c.tangents_out[i][0] || c.tangents_in[i][1] !== c.tangents_out[i][1];
    });
    $('toggle-closed').checked = state.closed;
    status(answer.reason ? `point added: ${answer.reason}` : 'point added');
    curveChanged(true);
  }

  /** Remove point i (right-click, or hover + Delete/Backspace); not below min_points. */
  function deletePoint(i) {
    const min = data.limits.min_points;
    if (state.points.length <= min) {
      status(`a curve needs at least ${min} points`);
      return;
    }
    for (const key of ['points', 'tangentsIn', 'tangentsOut', 'broken']) state[key].splice(i, 1);
    hero.hover = null;
    status('point removed');
    curveChanged(true);
  }

  function onHeroContextMenu(e) {
    if (!hero.view) return;
    const [x, y] = canvasXY(e);
    const m = pick(x, y);
    if (!m) return;
    e.preventDefault();
    if (m.kind === 'point') deletePoint(m.index);
  }

  function onKeyDown(e) {
    if (e.key !== 'Delete' && e.key !== 'Backspace') return;
    if (!hero.hover || hero.hover.kind !== 'point' || hero.drag) return;
    const tag = e.target && e.target.tagName;
    if (tag === 'INPUT' && e.target.type === 'text') return;
    e.preventDefault();
    deletePoint(hero.hover.index);
  }

  function setToggle(name, on) {
    if (!(name in state.toggles)) throw new Error(`unknown toggle ${name}`);
    state.toggles[name] = !!on;
    $(`toggle-${name}`).checked = !!on;
    hero.hover = null;
    drawHero();
  }

  function setupHero() {
    hero.s = surface('hero-canvas', (resized) => {
      if (resized && !hero.drag && data.curve) refit();
      drawHero();
    });
    const c = hero.s.canvas;
    c.addEventListener('pointerdown', onHeroPointerDown);
    c.addEventListener('pointermove', onHeroPointerMove);
    c.addEventListener('pointerup', onHeroPointerUp);
    c.addEventListener('pointercancel', onHeroPointerUp);
    c.addEventListener('pointerleave', () => {
      if (!hero.drag && hero.hover) {
        hero.hover = null;
        drawHero();
      }
    });
    c.addEventListener('dblclick', onHeroDoubleClick);
    c.addEventListener('contextmenu', onHeroContextMenu);
    window.addEventListener('keydown', onKeyDown);
    for (const name of Object.keys(state.toggles)) {
      $(`toggle-${name}`).addEventListener('change', (e) => setToggle(name, e.target.checked));
    }
    // an extra switch: open curve or closed loop
    const toolbar = document.querySelector('.toolbar');
    const label = document.createElement('label');
    label.innerHTML = '<input type="checkbox" id="toggle-closed"> closed loop';
    toolbar.appendChild(label);
    $('toggle-closed').addEventListener('change', (e) => {
      state.closed = e.target.checked;
      status(state.closed ? 'the last point now joins the first' : 'the loop is open again');
      curveChanged(true);
    });
  }

  // ---------------------------------------------------------------------------------------
  // 5. Sections 01-04
  // ---------------------------------------------------------------------------------------

  function scheduleRefresh() {
    if (refreshTimer !== null) clearTimeout(refreshTimer);
    refreshTimer = setTimeout(() => {
      refreshTimer = null;
      refreshSections();
      checkIdleSoon();
    }, REFRESH_DELAY);
  }

  /** Ask for sections 02-05 again, once the hero's curve request has settled. */
  function refreshSections() {
    if (refreshTimer !== null) {
      clearTimeout(refreshTimer);
      refreshTimer = null;
    }
    if (curveChannel.busy()) {
      refreshAfterCurve = true;
      return;
    }
    scrubChannel();
    arclengthChannel();
    approximationChannel();
  }

  // --- 01: the basis functions --------------------------------------------------------------

  const basisPlot = { s: null };

  function drawBasis() {
    const s = basisPlot.s;
    const ctx = begin(s);
    const b = data.basis;
    if (!b) return placeholder(ctx, s, 'loading…');
    const frame = plotFrame(s.w, s.h, { x: [0, 1], y: range(b.h, 0.06), xLabel: 't' });
    frame.axes(ctx);
    b.h.forEach((ys, k) => frame.line(ctx, b.t, ys, COLORS.series[k], 2.5));
  }

  // --- 02: derivatives and the t scrubber ----------------------------------------------------

  const scrub = { curveS: null, plotS: null, requested: 0, basisDerivative: null };

  function updateScrubRange(nSegments) {
    const input = $('scrub');
    if (Number(input.max) !== nSegments) {
      input.max = String(nSegments);
      input.step = String(0.001 * nSegments);
    }
    clampScrub();
    input.value = String(scrub.requested);
  }

  /** Move the scrubber to u (the server checks 0 <= u <= n_segments and answers an error
   *  otherwise, which the banner shows). */
  function setScrub(u) {
    scrub.requested = Number(u);
    $('scrub').value = String(u);
    scrubChannel();
  }

  /** Keep the scrubber inside the edited curve's parameter range. */
  function clampScrub() {
    const n = segmentCount();
    if (scrub.requested > n) scrub.requested = n;
    if (!(scrub.requested >= 0)) scrub.requested = 0;
  }

  const scrubChannel = channel(async () => {
    const n = segmentCount();
    const answer = await api('POST', '/api/scrub', { curve: curvePayload(), u: scrub.requested });
    if (!answer) {
      if (state.scrub.point) scrub.requested = state.scrub.u; // back to the last good place
      return;
    }
    state.scrub = {
      u: answer.u, segment: answer.segment, localT: answer.local_t,
      point: answer.point, velocity: answer.velocity, speed: answer.speed,
    };
    scrub.basisDerivative = answer.basis_derivative;
    const segments = data.curve ? data.curve.n_segments : n;
    $('scrub-readout').textContent =
      `segment ${answer.segment + 1} of ${segments}, local t = ${answer.local_t.toFixed(2)}`;
    $('scrub-point').textContent = fmtVec(answer.point);
    $('scrub-velocity').textContent = fmtVec(answer.velocity);
    $('scrub-speed').textContent = fmtNum(answer.speed);
    drawScrubCurve();
    drawScrubPlot();
  });

  function drawScrubCurve() {
    const s = scrub.curveS;
    const ctx = begin(s);
    const sc = state.scrub;
    if (!state.curve.points.length || !sc.point) return placeholder(ctx, s, 'loading…');
    const tip = [sc.point[0] + sc.velocity[0] * VELOCITY_SCALE, sc.point[1] + sc.velocity[1] * VELOCITY_SCALE];
    const view = curveViewFor(s, [tip]);
    drawCurveBackdrop(ctx, view, '#94a3b8', 3);
    // knots, to see the segments
    for (const p of state.points) dot(ctx, view.X(p[0]), view.Y(p[1]), 3.5, '#fff', COLORS.faint, 1.5);
    arrow(ctx, view.X(sc.point[0]), view.Y(sc.point[1]), view.X(tip[0]), view.Y(tip[1]), COLORS.velocity, 2.5);
    dot(ctx, view.X(sc.point[0]), view.Y(sc.point[1]), 6, COLORS.marker, '#fff', 2);
    ctx.font = FONT;
    ctx.fillStyle = COLORS.velocity;
    ctx.textAlign = 'left';
    ctx.textBaseline = 'bottom';
    ctx.fillText('P′(t) / 3', view.X(tip[0]) + 6, view.Y(tip[1]) - 2);
  }

  function drawScrubPlot() {
    const s = scrub.plotS;
    const ctx = begin(s);
    const b = data.basis;
    if (!b) return placeholder(ctx, s, 'loading…');
    const frame = plotFrame(s.w, s.h, { x: [0, 1], y: range(b.dh, 0.06), xLabel: 'local t' });
    frame.axes(ctx);
    b.dh.forEach((ys, k) => frame.line(ctx, b.t, ys, COLORS.series[k], 2.2));
    if (state.scrub.point) {
      const t = state.scrub.localT;
      frame.vline(ctx, t, COLORS.marker, 1.5);
      (scrub.basisDerivative || []).forEach((v, k) => dot(ctx, frame.X(t), frame.Y(v), 4, COLORS.series[k], '#fff', 1.5));
    }
  }

  // --- 03: the arc-length problem ---------------------------------------------------------

  const arc = { speedS: null, distS: null };

  const arclengthChannel = channel(async () => {
    const answer = await api('POST', '/api/arclength', { curve: curvePayload() });
    if (!answer) return;
    data.arclength = answer;
    $('arclength-total').textContent =
      `Length of this curve: ${fmtLen(answer.length)} units (the last value of s).`;
    drawSpeedPlot();
    drawDistancePlot();
    raceDataChanged();
  });

  function segmentLines(ctx, frame, uMax) {
    for (let k = 1; k < uMax; k++) frame.vline(ctx, k, '#e2e8f0', 1, [3, 3]);
  }

  function drawSpeedPlot() {
    const s = arc.speedS;
    const ctx = begin(s);
    const a = data.arclength;
    if (!a) return placeholder(ctx, s, 'loading…');
    const uMax = a.u[a.u.length - 1];
    const top = range([a.speed], 0)[1];
    const frame = plotFrame(s.w, s.h, { x: [0, uMax], y: [0, top * 1.1 || 1], xLabel: 'u', yLabel: '|P′(u)|' });
    frame.axes(ctx);
    segmentLines(ctx, frame, uMax);
    frame.line(ctx, a.u, a.speed, COLORS.velocity, 2.2);
  }

  function drawDistancePlot() {
    const s = arc.distS;
    const ctx = begin(s);
    const a = data.arclength;
    if (!a) return placeholder(ctx, s, 'loading…');
    const uMax = a.u[a.u.length - 1];
    const frame = plotFrame(s.w, s.h, { x: [0, uMax], y: [0, a.length * 1.08 || 1], xLabel: 'u', yLabel: 's(u)' });
    frame.axes(ctx);
    segmentLines(ctx, frame, uMax);
    ctx.save();
    ctx.strokeStyle = COLORS.faint;
    ctx.setLineDash([5, 4]);
    ctx.beginPath();
    ctx.moveTo(frame.X(0), frame.Y(a.length));
    ctx.lineTo(frame.X(uMax), frame.Y(a.length));
    ctx.stroke();
    ctx.restore();
    ctx.font = FONT;
    ctx.fillStyle = COLORS.soft;
    ctx.textAlign = 'right';
    ctx.textBaseline = 'bottom';
    ctx.fillText(`L = ${fmtLen(a.length)}`, frame.X(uMax) - 6, frame.Y(a.length) - 3);
    frame.line(ctx, a.u, a.distance, COLORS.series[3], 2.4);
  }

  // --- 04: the chord approximation -----------------------------------------------------------

  const approx = { curveS: null, plotS: null };

  /** Set the chord table's samples per segment (the server checks the limits; an error
   *  shows in the banner and the last good value comes back). */
  function setSamples(k) {
    state.samples = Number(k);
    $('samples').value = String(k);
    $('samples-readout').textContent = String(k);
    approximationChannel();
  }

  const approximationChannel = channel(async () => {
    const answer = await api('POST', '/api/approximation', { curve: curvePayload(), samples: state.samples });
    if (!answer) {
      if (data.approximation) {
        state.samples = data.approximation.samples;
        $('samples').value = String(state.samples);
        $('samples-readout').textContent = String(state.samples);
      }
      return;
    }
    data.approximation = answer;
    state.readouts = {
      length: answer.length,
      chordLength: answer.chord_length,
      lengthError: answer.length_error,
      distanceError: answer.distance_error,
    };
    $('readout-length').textContent = fmtLen(answer.length);
    $('readout-chord').textContent = fmtLen(answer.chord_length);
    $('readout-length-error').textContent = fmt3(answer.length_error);
    $('readout-distance-error').textContent = fmt3(answer.distance_error);
    drawChords();
    drawSweep();
  });

  function drawChords() {
    const s = approx.curveS;
    const ctx = begin(s);
    const a = data.approximation;
    if (!a || !state.curve.points.length) return placeholder(ctx, s, 'loading…');
    const view = curveViewFor(s, a.chord_points);
    drawCurveBackdrop(ctx, view, '#cbd5e1', 5);
    ctx.strokeStyle = COLORS.series[0];
    ctx.lineWidth = 1.6;
    ctx.lineJoin = 'round';
    polyline(ctx, view, a.chord_points);
    ctx.stroke();
    const r = a.chord_points.length > 200 ? 1.6 : 3;
    for (const p of a.chord_points) dot(ctx, view.X(p[0]), view.Y(p[1]), r, COLORS.series[1]);
    ctx.font = FONT;
    ctx.fillStyle = COLORS.soft;
    ctx.textAlign = 'left';
    ctx.textBaseline = 'top';
    ctx.fillText(`${a.chord_points.length - 1} chords`, 8, 6);
  }

  function drawSweep() {
    const s = approx.plotS;
    const ctx = begin(s);
    const a = data.approximation;
    if (!a) return placeholder(ctx, s, 'loading…');
    const sw = a.sweep;
    const positive = (v) => Math.max(v, 1e-17);
    const le = sw.length_error.map(positive);
    const de = sw.distance_error.map(positive);
    const cur = [positive(a.length_error), positive(a.distance_error)];
    const all = le.concat(de, cur);
    const lo = Math.pow(10, Math.floor(Math.log10(Math.min(...all))));
    const hi = Math.pow(10, Math.ceil(Math.log10(Math.max(...all))));
    const xs = sw.samples;
    const frame = plotFrame(s.w, s.h, {
      x: [xs[0], xs[xs.length - 1]], y: [lo, hi === lo ? lo * 10 : hi], logX: true, logY: true,
      xTicks: xs.filter((k) => (k & (k - 1)) === 0), xLabel: 'samples per segment', yLabel: 'error',
    });
    frame.axes(ctx);
    frame.vline(ctx, a.samples, COLORS.marker, 1.5, [4, 3]);
    [le, de].forEach((ys, k) => {
      frame.line(ctx, xs, ys, COLORS.series[k], 2);
      xs.forEach((x, i) => dot(ctx, frame.X(x), frame.Y(ys[i]), 2.5, COLORS.series[k]));
    });
    cur.forEach((v, k) => dot(ctx, frame.X(a.samples), frame.Y(v), 5.5, COLORS.series[k], '#fff', 2));
  }

  // ---------------------------------------------------------------------------------------
  // 6. Section 05: the race
  // ---------------------------------------------------------------------------------------

  const race = {
    lanes: null,       // {naive: {s, speedS, off, speedOff, frame}, arclength: {...}}
    raf: 0,
    visible: false,
    yTop: 1,
  };
  const LANES = ['naive', 'arclength'];

  function raceData() {
    return data.arclength ? data.arclength.race : null;
  }

  /** New /api/arclength answer: pre-render the static layers and show the current frame. */
  function raceDataChanged() {
    const r = raceData();
    if (!r) return;
    state.race.steps = r.steps;
    if (state.race.frame > r.steps) state.race.frame = 0;
    prerenderRace();
    drawRaceFrame();
    updateRaceLoop();
  }

  /** The static part of each lane: curve, start mark and every few frames' positions (their
   *  spacing is the point of the demo); and the speed plot's axes. */
  function prerenderRace() {
    const r = raceData();
    if (!r) return;
    let top = 0;
    for (const name of LANES) for (const v of r[name].speed) if (v > top) top = v;
    race.yTop = (top || 1) * 1.15;
    for (const name of LANES) {
      const lane = race.lanes[name];
      const lap = r[name];
      begin(lane.s);        // size the visible canvases' backing stores like the layers
      begin(lane.speedS);
      lane.off = offscreenFor(lane.s);
      const ctx = lane.off.ctx;
      lane.view = curveViewFor(lane.s, lap.points);
      drawCurveBackdrop(ctx, lane.view, '#cbd5e1', 6);
      const stride = Math.max(1, Math.round(r.steps / 40));
      for (let i = 0; i <= r.steps; i += stride) {
        dot(ctx, lane.view.X(lap.points[i][0]), lane.view.Y(lap.points[i][1]), 2.2, COLORS.soft);
      }
      const p0 = lap.points[0];
      dot(ctx, lane.view.X(p0[0]), lane.view.Y(p0[1]), 4, '#fff', COLORS.ink, 1.5);
      ctx.font = FONT;
      ctx.fillStyle = COLORS.soft;
      ctx.textAlign = 'left';
      ctx.textBaseline = 'top';
      ctx.fillText(`dots: the marker every ${stride} frames`, 8, 6);

      lane.speedOff = offscreenFor(lane.speedS);
      lane.frameMap = plotFrame(lane.speedS.w, lane.speedS.h, {
        x: [0, r.steps], y: [0, race.yTop], xLabel: 'frame', yLabel: 'distance per frame',
        margin: { l: 50, b: 26, t: 22 },
      });
      lane.frameMap.axes(lane.speedOff.ctx);
      lane.frames = lap.speed.map((_, i) => i);
    }
  }

  /** Draw state.race.frame on both lanes: static layer, marker, speed trace so far. */
  function drawRaceFrame() {
    const r = raceData();
    if (!r || !race.lanes.naive.off) return;
    const f = state.race.frame;
    for (const name of LANES) {
      const lane = race.lanes[name];
      const lap = r[name];
      const color = COLORS[name];
      const ctx = lane.s.ctx;
      ctx.setTransform(1, 0, 0, 1, 0, 0);
      ctx.clearRect(0, 0, lane.s.canvas.width, lane.s.canvas.height);
      blit(lane.s, lane.off);
      const p = lap.points[f];
      dot(ctx, lane.view.X(p[0]), lane.view.Y(p[1]), 8, color, '#fff', 2.5);

      const sctx = lane.speedS.ctx;
      sctx.setTransform(1, 0, 0, 1, 0, 0);
      sctx.clearRect(0, 0, lane.speedS.canvas.width, lane.speedS.canvas.height);
      blit(lane.speedS, lane.speedOff);
      lane.frameMap.line(sctx, lane.frames, lap.speed, color, 2, f + 1);
      dot(sctx, lane.frameMap.X(f), lane.frameMap.Y(lap.speed[f]), 3.5, color);
    }
  }

  /** The race surfaces changed size: their backing stores must follow, then pre-render. */
  function raceResized() {
    prerenderRace();
    drawRaceFrame();
  }

  function raceShouldRun() {
    return state.race.playing && race.visible && raceData() !== null;
  }

  /** Start or stop the rAF loop to match playing && visible && data. */
  function updateRaceLoop() {
    if (raceShouldRun()) {
      if (!race.raf) race.raf = requestAnimationFrame(raceTick);
    } else if (race.raf) {
      cancelAnimationFrame(race.raf);
      race.raf = 0;
    }
    $('race-toggle').textContent = state.race.playing ? 'Pause' : 'Play';
    $('race-status').textContent = state.race.playing && !race.visible ? 'plays when on screen' : '';
  }

  /** One rAF callback: advance ONE race entry, draw it, log it, ask for the next frame. */
  function raceTick(time) {
    race.raf = 0;
    if (!raceShouldRun()) return;
    const r = raceData();
    state.race.frame = (state.race.frame + 1) % (r.steps + 1);
    drawRaceFrame();
    const f = state.race.frame;
    raceLog.push({
      time,
      frame: f,
      naive: { u: r.naive.u[f], point: r.naive.points[f] },
      arclength: { u: r.arclength.u[f], point: r.arclength.points[f] },
    });
    if (raceLog.length > RACE_LOG_MAX) raceLog.splice(0, raceLog.length - RACE_LOG_MAX);
    race.raf = requestAnimationFrame(raceTick);
  }

  function playRace() {
    state.race.playing = true;
    updateRaceLoop();
  }

  function pauseRace() {
    state.race.playing = false;
    updateRaceLoop();
  }

  function setupRace() {
    race.lanes = {};
    for (const name of LANES) {
      race.lanes[name] = {
        s: surface(`race-${name}`, raceResized),
        speedS: surface(`race-${name}-speed`, raceResized),
        off: null,
      };
    }
    $('race-toggle').addEventListener('click', () => (state.race.playing ? pauseRace() : playRace()));
    new IntersectionObserver((entries) => {
      race.visible = entries[entries.length - 1].isIntersecting;
      updateRaceLoop();
    }).observe($('race'));
  }

  // ---------------------------------------------------------------------------------------
  // 7. Section 06: the car on the 3D track
  // ---------------------------------------------------------------------------------------

  const car = {
    s: null,
    raf: 0,
    visible: false,
    yaw: -0.75,          // view angles (radians), turned by dragging
    pitch: 0.55,
    follow: false,       // close-up that follows the car
    requestedMode: null,
    drag: null,
    scene: null,         // derived once per /api/car answer: centre, radius, ground
  };

  const LIGHT = normalize([0.35, -0.45, 0.82]);

  function normalize(v) {
    const n = Math.hypot(v[0], v[1], v[2]) || 1;
    return [v[0] / n, v[1] / n, v[2] / n];
  }

  const carChannel = channel(async () => {
    const mode = car.requestedMode;
    const answer = await api('GET', `/api/car?mode=${encodeURIComponent(mode)}`);
    if (!answer) {
      showCarMode(); // back to the mode actually shown
      return;
    }
    data.car = answer;
    state.car.mode = answer.mode;
    if (state.car.frame >= answer.steps) state.car.frame = 0;
    car.scene = carScene(answer);
    showCarMode();
    drawCar();
    updateCarLoop();
  });

  /** Centre, size and ground height of the track (for the camera and the grid). */
  function carScene(d) {
    let lo = [Infinity, Infinity, Infinity], hi = [-Infinity, -Infinity, -Infinity];
    for (const p of d.track) {
      for (let k = 0; k < 3; k++) {
        if (p[k] < lo[k]) lo[k] = p[k];
        if (p[k] > hi[k]) hi[k] = p[k];
      }
    }
    const centre = [(lo[0] + hi[0]) / 2, (lo[1] + hi[1]) / 2, (lo[2] + hi[2]) / 2];
    const radius = Math.max(Math.hypot(hi[0] - lo[0], hi[1] - lo[1], hi[2] - lo[2]) / 2, 1);
    return { lo, hi, centre, radius, ground: lo[2] - 0.3 };
  }

  /** The camera: orbit (yaw about +z, pitch above the horizon) around a target point; returns
   *  project(p) -> [sx, sy, depth] in CSS px and the eye position in world coordinates. */
  function carCamera(w, h, target, distance) {
    const cy = Math.cos(car.yaw), sy = Math.sin(car.yaw);
    const cp = Math.cos(car.pitch), sp = Math.sin(car.pitch);
    const focal = (h / 2) / Math.tan((40 * Math.PI) / 360);
    const project = (p) => {
      const x = p[0] - target[0], y = p[1] - target[1], z = p[2] - target[2];
      const x1 = cy * x + sy * y;           // turn the world by -yaw about z
      const y1 = -sy * x + cy * y;
      const depth = y1 * cp - z * sp + distance;  // along the view direction (0, cp, -sp)
      const up = y1 * sp + z * cp;                 // along the camera's up (0, sp, cp)
      return [w / 2 + (focal * x1) / depth, h / 2 - (focal * up) / depth, depth];
    };
    const eye = [target[0] + sy * distance * cp, target[1] - cy * distance * cp, target[2] + distance * sp];
    return { project, eye };
  }

  /** Stroke a 3D polyline, breaking it where it passes behind the camera. */
  function stroke3D(ctx, pts, project) {
    ctx.beginPath();
    let pen = false;
    for (const p of pts) {
      const q = project(p);
      if (q[2] < 0.5) {
        pen = false;
        continue;
      }
      if (pen) ctx.lineTo(q[0], q[1]);
      else ctx.moveTo(q[0], q[1]);
      pen = true;
    }
    ctx.stroke();
  }

  function drawCar() {
    const s = car.s;
    const ctx = begin(s);
    const d = data.car;
    if (!d || !car.scene) return placeholder(ctx, s, 'loading the track…');
    const sc = car.scene;
    const verts = d.frames[state.car.frame];
    let target = sc.centre;
    let distance = sc.radius * 1.95;
    if (car.follow) {
      // aim at the car's middle, from a few car lengths away
      target = [0, 0, 0];
      for (const v of verts) for (let k = 0; k < 3; k++) target[k] += v[k] / verts.length;
      let size = 0;
      for (const v of verts) size = Math.max(size, Math.hypot(v[0] - target[0], v[1] - target[1], v[2] - target[2]));
      distance = Math.max(size * 5, 1);
    }
    const { project, eye } = carCamera(s.w, s.h, target, distance);
    ctx.lineCap = 'round';
    ctx.lineJoin = 'round';

    // ground grid, every 10 m (sampled so lines can be cut at the camera)
    const step = 10;
    const gx0 = Math.floor((sc.lo[0] - 15) / step) * step, gx1 = Math.ceil((sc.hi[0] + 15) / step) * step;
    const gy0 = Math.floor((sc.lo[1] - 15) / step) * step, gy1 = Math.ceil((sc.hi[1] + 15) / step) * step;
    ctx.strokeStyle = '#dde4ee';
    ctx.lineWidth = 1;
    for (let x = gx0; x <= gx1; x += step) {
      const line = [];
      for (let y = gy0; y <= gy1; y += 2.5) line.push([x, y, sc.ground]);
      stroke3D(ctx, line, project);
    }
    for (let y = gy0; y <= gy1; y += step) {
      const line = [];
      for (let x = gx0; x <= gx1; x += 2.5) line.push([x, y, sc.ground]);
      stroke3D(ctx, line, project);
    }

    // the track's shadow on the ground and posts down to it, so its height reads
    ctx.strokeStyle = 'rgba(100, 116, 139, 0.28)';
    ctx.lineWidth = 3;
    stroke3D(ctx, d.track.map((p) => [p[0], p[1], sc.ground]), project);
    ctx.strokeStyle = 'rgba(100, 116, 139, 0.35)';
    ctx.lineWidth = 1;
    const postStride = Math.max(1, Math.round(d.track.length / 36));
    for (let i = 0; i < d.track.length; i += postStride) {
      const p = d.track[i];
      stroke3D(ctx, [[p[0], p[1], sc.ground], p], project);
    }

    // the track: a dark road with a light centre line
    ctx.strokeStyle = '#334155';
    ctx.lineWidth = 5;
    stroke3D(ctx, d.track, project);
    ctx.strokeStyle = '#e2e8f0';
    ctx.lineWidth = 1.2;
    stroke3D(ctx, d.track, project);

    // the car: back faces culled, the rest sorted far to near (painter's algorithm), each
    // flat-shaded by its normal (faces are counter-clockwise seen from outside)
    const projected = verts.map(project);
    const faces = [];
    for (const face of d.faces) {
      const n = newellNormal(face.map((i) => verts[i]));
      const c = [0, 0, 0];
      for (const i of face) for (let k = 0; k < 3; k++) c[k] += verts[i][k] / face.length;
      const toEye = [eye[0] - c[0], eye[1] - c[1], eye[2] - c[2]];
      if (n[0] * toEye[0] + n[1] * toEye[1] + n[2] * toEye[2] <= 0) continue;
      if (face.some((i) => projected[i][2] < 0.5)) continue;
      let depth = 0;
      for (const i of face) depth += projected[i][2] / face.length;
      const light = Math.max(0, n[0] * LIGHT[0] + n[1] * LIGHT[1] + n[2] * LIGHT[2]);
      faces.push({ face, depth, shade: 0.42 + 0.58 * light });
    }
    faces.sort((a, b) => b.depth - a.depth);
    for (const f of faces) {
      const rgb = COLORS.car.map((c) => Math.round(c * f.shade + 255 * 0.08 * f.shade));
      ctx.fillStyle = `rgb(${rgb.join(',')})`;
      ctx.strokeStyle = 'rgba(15, 23, 42, 0.55)';
      ctx.lineWidth = 0.8;
      ctx.beginPath();
      f.face.forEach((i, k) => (k ? ctx.lineTo(projected[i][0], projected[i][1]) : ctx.moveTo(projected[i][0], projected[i][1])));
      ctx.closePath();
      ctx.fill();
      ctx.stroke();
    }

    ctx.font = FONT;
    ctx.fillStyle = COLORS.soft;
    ctx.textAlign = 'left';
    ctx.textBaseline = 'top';
    ctx.fillText(`${modeLabel(d.mode)} · frame ${state.car.frame + 1} of ${d.steps} · lap ${fmtLen(d.length)} m`, 10, 8);
  }

  /** Unit normal of a planar polygon (Newell's method), for culling and shading. */
  function newellNormal(pts) {
    let nx = 0, ny = 0, nz = 0;
    for (let i = 0; i < pts.length; i++) {
      const a = pts[i], b = pts[(i + 1) % pts.length];
      nx += (a[1] - b[1]) * (a[2] + b[2]);
      ny += (a[2] - b[2]) * (a[0] + b[0]);
      nz += (a[0] - b[0]) * (a[1] + b[1]);
    }
    return normalize([nx, ny, nz]);
  }

  function carShouldRun() {
    return state.car.playing && car.visible && data.car !== null;
  }

  function updateCarLoop() {
    if (carShouldRun()) {
      if (!car.raf) car.raf = requestAnimationFrame(carTick);
    } else if (car.raf) {
      cancelAnimationFrame(car.raf);
      car.raf = 0;
    }
    $('car-toggle').textContent = state.car.playing ? 'Pause' : 'Play';
  }

  /** One rAF callback: the car moves one frame. */
  function carTick() {
    car.raf = 0;
    if (!carShouldRun()) return;
    state.car.frame = (state.car.frame + 1) % data.car.steps;
    drawCar();
    car.raf = requestAnimationFrame(carTick);
  }

  function playCar() {
    state.car.playing = true;
    updateCarLoop();
  }

  function pauseCar() {
    state.car.playing = false;
    updateCarLoop();
  }

  function setCarMode(mode) {
    car.requestedMode = String(mode);
    showCarMode(car.requestedMode);
    carChannel();
  }

  /** Mark the mode button that is shown (or, while loading, the one asked for). */
  function showCarMode(mode) {
    const shown = mode || state.car.mode;
    for (const b of $('car-modes').querySelectorAll('button')) {
      b.setAttribute('aria-checked', String(b.dataset.mode === shown));
    }
  }

  function modeLabel(mode) {
    return mode === 'rotation_minimizing' ? 'rotation-minimizing' : mode.replace(/_/g, ' ');
  }

  function setupCar(modes) {
    car.s = surface('car-canvas', () => drawCar());
    const box = $('car-modes');
    box.textContent = '';
    for (const mode of modes) {
      const b = document.createElement('button');
      b.type = 'button';
      b.setAttribute('role', 'radio');
      b.dataset.mode = mode;
      b.textContent = modeLabel(mode);
      b.addEventListener('click', () => setCarMode(mode));
      box.appendChild(b);
    }
    const follow = document.createElement('label');
    follow.className = 'small';
    follow.innerHTML = '<input type="checkbox" id="car-follow"> close-up';
    box.parentNode.appendChild(follow);
    $('car-follow').addEventListener('change', (e) => {
      car.follow = e.target.checked;
      if (!car.raf) drawCar();
    });
    $('car-toggle').addEventListener('click', () => (state.car.playing ? pauseCar() : playCar()));

    // drag to turn the view
    const c = car.s.canvas;
    c.addEventListener('pointerdown', (e) => {
      if (e.button !== 0) return;
      c.setPointerCapture(e.pointerId);
      car.drag = { x: e.clientX, y: e.clientY, id: e.pointerId };
      c.classList.add('dragging');
    });
    c.addEventListener('pointermove', (e) => {
      if (!car.drag || e.pointerId !== car.drag.id) return;
      car.yaw -= (e.clientX - car.drag.x) * 0.008;
      car.pitch = Math.min(1.45, Math.max(0.05, car.pitch + (e.clientY - car.drag.y) * 0.006));
      car.drag.x = e.clientX;
      car.drag.y = e.clientY;
      if (!car.raf) drawCar(); // while playing, the next frame shows the new view
    });
    const end = (e) => {
      if (!car.drag || e.pointerId !== car.drag.id) return;
      car.drag = null;
      c.classList.remove('dragging');
    };
    c.addEventListener('pointerup', end);
    c.addEventListener('pointercancel', end);
    new IntersectionObserver((entries) => {
      car.visible = entries[entries.length - 1].isIntersecting;
      updateCarLoop();
    }).observe(c);
  }

  // ---------------------------------------------------------------------------------------
  // 8. Start-up and window.explainer
  // ---------------------------------------------------------------------------------------

  async function loadBasis() {
    const answer = await api('GET', '/api/basis');
    if (!answer) return;
    data.basis = answer;
    drawBasis();
    drawScrubPlot();
  }

  async function start() {
    openSocket();
    setupHero();
    basisPlot.s = surface('basis-plot', drawBasis);
    scrub.curveS = surface('scrub-canvas', drawScrubCurve);
    scrub.plotS = surface('dbasis-plot', drawScrubPlot);
    arc.speedS = surface('speed-plot', drawSpeedPlot);
    arc.distS = surface('distance-plot', drawDistancePlot);
    approx.curveS = surface('chord-canvas', drawChords);
    approx.plotS = surface('sweep-plot', drawSweep);
    setupRace();
    $('scrub').addEventListener('input', (e) => setScrub(Number(e.target.value)));
    $('samples').addEventListener('input', (e) => setSamples(Number(e.target.value)));
    drawHero();

    const basisLoaded = loadBasis();
    const answer = await api('GET', '/api/start');
    if (!answer) {
      setupCar(data.carModes);
      booting = false;
      await basisLoaded;
      checkIdleSoon();
      return;
    }
    const c = answer.curve;
    data.limits = Object.assign({}, data.limits, answer.limits || {});
    data.carModes = answer.car_modes && answer.car_modes.length ? answer.car_modes : data.carModes;
    state.points = c.points;
    state.tangentsIn = c.tangents_in;
    state.tangentsOut = c.tangents_out;
    state.closed = !!c.closed;
    state.broken = c.points.map((_, i) =>
      c.tangents_in[i][0] !== c.tangents_out[i][0] || c.tangents_in[i][1] !== c.tangents_out[i][1]);
    $('toggle-closed').checked = state.closed;
    state.race.steps = answer.race_steps || 0;
    state.car.mode = data.carModes[0];

    const samples = $('samples');
    samples.min = String(data.limits.min_samples);
    samples.max = String(data.limits.max_samples);
    state.samples = answer.samples || state.samples;
    samples.value = String(state.samples);
    $('samples-readout').textContent = String(state.samples);

    scrub.requested = Math.round(segmentCount() * 0.4 * 1000) / 1000;
    updateScrubRange(segmentCount());

    setupCar(data.carModes);
    curveChannel();     // the hero first; the sections follow once it has answered
    refreshSections();
    setCarMode(state.car.mode);
    booting = false;
    checkIdleSoon();
  }

  window.explainer = {
    state,
    handles,
    latencies,
    raceLog,
    setSamples,
    setScrub,
    playRace,
    pauseRace,
    playCar,
    pauseCar,
    setCarMode,
    setToggle,
    idle,
  };

  start();
})();
