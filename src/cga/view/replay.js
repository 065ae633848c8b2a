// The replay of cga evaluations (issue 13).  Data: the <script id="cga-data"> JSON that
// cga.view.replay writes.  Times are clock quanta (0.1 ms) inside, seconds on screen;
// poses are arena units and radians.  The motion between two recorded events is one
// closed-form piece, so the pose at any time is computed exactly, with the formula of
// cga.world.motion.pose_at, not sampled.
(function () {
  "use strict";
  const D = JSON.parse(document.getElementById("cga-data").textContent);
  const Q = D.robot.quanta_per_tick;          // quanta per tick (10 ms)
  const TICKS_PER_S = 100;
  const COLORS = ["#1f3fd0", "#d07000", "#108040", "#a020a0", "#008b8b", "#8b4513", "#505050"];
  const TRACK_COLORS = ["#8fa8f0", "#f0b878", "#80c898", "#d890d8", "#80c8c8", "#c8a080", "#a0a0a0"];
  const BUMP_COLOR = "#e00000";

  function bytes(s) {
    const bin = atob(s);
    const u = new Uint8Array(bin.length);
    for (let i = 0; i < bin.length; i++) u[i] = bin.charCodeAt(i);
    return u.buffer;
  }

  function wheel(a, b) {
    const vl = a * D.robot.speed, vr = b * D.robot.speed;
    return [0.5 * (vl + vr), (vr - vl) / D.robot.track];
  }

  function poseAt(x, y, th, v, w, t) {
    if (w === 0) return [x + v * t * Math.cos(th), y + v * t * Math.sin(th), th];
    const th1 = th + w * t, r = v / w;
    return [x + r * (Math.sin(th1) - Math.sin(th)), y - r * (Math.cos(th1) - Math.cos(th)), th1];
  }

  // Index of the last element of sorted array a that is <= x, or -1.
  function lastAtOrBefore(a, x) {
    let lo = 0, hi = a.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (a[mid] <= x) lo = mid + 1; else hi = mid; }
    return lo - 1;
  }

  // Index of the first element of sorted array a that is >= x (a.length if none).
  function firstAtOrAfter(a, x) {
    let lo = 0, hi = a.length;
    while (lo < hi) { const mid = (lo + hi) >> 1; if (a[mid] < x) lo = mid + 1; else hi = mid; }
    return lo;
  }

  const start = [D.arena.start[0], D.arena.start[1], D.arena.start[2] * Math.PI / 180];

  function makeTrack(T, k) {
    const t = new Int32Array(bytes(T.motion_t));
    const pose = new Float64Array(bytes(T.motion_pose));
    const state = new Int8Array(bytes(T.motion_state));
    const n = t.length;
    // Each motion: start time and pose, (v, w), and how long it moved (a contact stops it).
    const t0 = new Int32Array(n), sx = new Float64Array(n), sy = new Float64Array(n), sth = new Float64Array(n);
    const v = new Float64Array(n), w = new Float64Array(n), moved = new Float64Array(n);
    let px = start[0], py = start[1], pth = start[2], pt = 0;
    for (let i = 0; i < n; i++) {
      t0[i] = pt; sx[i] = px; sy[i] = py; sth[i] = pth;
      const vw = wheel(state[3 * i], state[3 * i + 1]);
      v[i] = vw[0]; w[i] = vw[1];
      const x1 = pose[3 * i], y1 = pose[3 * i + 1], th1 = pose[3 * i + 2];
      const dur = (t[i] - pt) / Q;
      if (!state[3 * i + 2]) moved[i] = dur;
      else if (w[i] !== 0) moved[i] = (th1 - pth) / w[i];
      else if (v[i] !== 0) moved[i] = Math.hypot(x1 - px, y1 - py) / Math.abs(v[i]);
      else moved[i] = 0;
      px = x1; py = y1; pth = th1; pt = t[i];
    }
    // The drawn track: arcs sampled every 3 degrees (the robot's own pose is exact).
    const pts = [start[0], start[1]], segEnd = new Int32Array(n);
    for (let i = 0; i < n; i++) {
      if (v[i] !== 0 && w[i] !== 0) {
        const steps = Math.max(1, Math.ceil(Math.abs(w[i] * moved[i]) / (3 * Math.PI / 180)));
        for (let s = 1; s < steps; s++) {
          const p = poseAt(sx[i], sy[i], sth[i], v[i], w[i], moved[i] * s / steps);
          pts.push(p[0], p[1]);
        }
      }
      pts.push(pose[3 * i], pose[3 * i + 1]);
      segEnd[i] = pts.length / 2 - 1;
    }
    return {
      index: k, name: T.name, note: T.note, task: T.task, listing: T.listing, lineOf: T.line_of, end: T.end, result: T.result,
      where: T.where || null,
      t, pose, state, t0, sx, sy, sth, v, w, moved, pts, segEnd,
      stepT: new Int32Array(bytes(T.step_t)), stepAt: new Uint8Array(bytes(T.step_at)),
      readT: new Int32Array(bytes(T.read_t)), readValue: new Uint8Array(bytes(T.read_value)),
      color: COLORS[k % COLORS.length], trackColor: TRACK_COLORS[k % TRACK_COLORS.length],
    };
  }

  const tracks = D.tracks.map(makeTrack);
  const END = Math.max(...tracks.map(tr => tr.end));

  // The pose of track tr at time q (quanta), and the index of the motion under way.
  function poseOf(tr, q) {
    const n = tr.t.length;
    if (n === 0 || q <= 0) return { x: start[0], y: start[1], th: start[2], motion: n ? 0 : -1 };
    const i = firstAtOrAfter(tr.t, q);
    if (i >= n) return { x: tr.pose[3 * n - 3], y: tr.pose[3 * n - 2], th: tr.pose[3 * n - 1], motion: n - 1 };
    if (q === tr.t[i]) return { x: tr.pose[3 * i], y: tr.pose[3 * i + 1], th: tr.pose[3 * i + 2], motion: i };
    const dt = (q - tr.t0[i]) / Q;
    if (dt >= tr.moved[i]) return { x: tr.pose[3 * i], y: tr.pose[3 * i + 1], th: tr.pose[3 * i + 2], motion: i };
    const p = poseAt(tr.sx[i], tr.sy[i], tr.sth[i], tr.v[i], tr.w[i], dt);
    return { x: p[0], y: p[1], th: p[2], motion: i };
  }

  // The executor's state of track tr at time q: the instruction running, the last readings.
  function programOf(tr, q) {
    const s = lastAtOrBefore(tr.stepT, q);
    const out = { gene: -1, index: -1, line: -1, s1: null, s3: null, lightAt: null, bumper: null, bumpAt: null };
    if (s >= 0) {
      out.gene = tr.stepAt[2 * s]; out.index = tr.stepAt[2 * s + 1];
      out.line = out.gene < tr.lineOf.length ? tr.lineOf[out.gene][out.index] : -1;
    }
    for (let r = lastAtOrBefore(tr.readT, q); r >= 0 && (out.s1 === null || out.bumper === null); r--) {
      const kind = tr.readValue[3 * r];
      if (kind === 0 && out.s1 === null) { out.s1 = tr.readValue[3 * r + 1]; out.s3 = tr.readValue[3 * r + 2]; out.lightAt = tr.readT[r]; }
      if (kind === 1 && out.bumper === null) { out.bumper = tr.readValue[3 * r + 1] === 1; out.bumpAt = tr.readT[r]; }
    }
    return out;
  }

  // ------------------------------------------------------------------ drawing
  const canvas = document.getElementById("arena");
  const ctx = canvas.getContext("2d");
  const MARGIN = 12;
  const scale = (canvas.width - 2 * MARGIN) / Math.max(D.arena.width, D.arena.height);
  function toCanvas(x, y) { return [MARGIN + x * scale, canvas.height - MARGIN - y * scale]; }

  // Where the line to the light crosses a box or a wall, both sensors read the room's
  // light only (cga.world.light.in_shadow).  That region is the union, over every edge of
  // every box and wall, of the edge pushed away from the light past the arena's far side.
  const SHADOW_COLOR = "#dcdce8";
  function drawShadows(g, ax, ay) {
    const [lx, ly] = D.arena.light;
    const reach = 2 * Math.hypot(D.arena.width, D.arena.height);
    const away = ([x, y]) => { const d = Math.hypot(x - lx, y - ly) || 1; return [x + reach * (x - lx) / d, y + reach * (y - ly) / d]; };
    const boxes = D.arena.rects.map(([x0, y0, x1, y1]) => [[x0, y0], [x1, y0], [x1, y1], [x0, y1]]);
    g.save();
    g.beginPath(); g.rect(ax, ay, D.arena.width * scale, D.arena.height * scale); g.clip();
    g.fillStyle = SHADOW_COLOR;
    // One path, every piece turning the same way, filled once: the non-zero rule gives their
    // union, with no seams where pieces overlap.
    g.beginPath();
    for (const corners of boxes.concat(D.arena.walls || [])) {
      corners.forEach((a, i) => {
        const b = corners[(i + 1) % corners.length];
        const quad = [a, b, away(b), away(a)].map(([x, y]) => toCanvas(x, y));
        let area = 0;
        quad.forEach(([x0, y0], k) => { const [x1, y1] = quad[(k + 1) % 4]; area += x0 * y1 - x1 * y0; });
        if (area < 0) quad.reverse();
        quad.forEach(([cx, cy], k) => { if (k) g.lineTo(cx, cy); else g.moveTo(cx, cy); });
        g.closePath();
      });
    }
    g.fill("nonzero");
    g.restore();
  }

  const background = document.createElement("canvas");
  background.width = canvas.width; background.height = canvas.height;
  (function drawBackground() {
    const g = background.getContext("2d");
    g.fillStyle = "#ffffff"; g.fillRect(0, 0, background.width, background.height);
    const [ax, ay] = toCanvas(0, D.arena.height);
    g.strokeStyle = "#000"; g.lineWidth = 2;
    g.strokeRect(ax, ay, D.arena.width * scale, D.arena.height * scale);
    if (D.arena.shadows) drawShadows(g, ax, ay);
    g.fillStyle = "#8c8c8c";
    for (const [x0, y0, x1, y1] of D.arena.rects) {
      const [cx, cy] = toCanvas(x0, y1);
      g.fillRect(cx, cy, (x1 - x0) * scale, (y1 - y0) * scale);
    }
    for (const corners of D.arena.walls || []) {
      g.beginPath();
      corners.forEach(([x, y], i) => { const [cx, cy] = toCanvas(x, y); if (i) g.lineTo(cx, cy); else g.moveTo(cx, cy); });
      g.closePath(); g.fill();
    }
    const [lx, ly] = toCanvas(D.arena.light[0], D.arena.light[1]);
    const goal = D.arena.goal || D.arena.light;  // the success disc is around the goal (the light unless a task sets one)
    const [gx, gy] = toCanvas(goal[0], goal[1]);
    g.strokeStyle = "#e0a000"; g.lineWidth = 1; g.setLineDash([4, 3]);
    g.beginPath(); g.arc(gx, gy, D.arena.success_radius * scale, 0, 2 * Math.PI); g.stroke();
    g.setLineDash([]);
    g.fillStyle = "#ffc000"; g.beginPath(); g.arc(lx, ly, 7, 0, 2 * Math.PI); g.fill();
    const [sx, sy] = toCanvas(start[0], start[1]);
    g.strokeStyle = "#2a8a2a"; g.lineWidth = 2; g.beginPath(); g.arc(sx, sy, 5, 0, 2 * Math.PI); g.stroke();
  })();

  function drawTrack(tr, q, p) {
    const last = p.motion;  // motions before it are complete (or it is, if q is at its end)
    const whole = last < 0 ? 0 : (q >= tr.t[last] ? tr.segEnd[last] : (last > 0 ? tr.segEnd[last - 1] : 0));
    ctx.strokeStyle = tr.trackColor; ctx.lineWidth = 2;
    ctx.beginPath();
    let [cx, cy] = toCanvas(tr.pts[0], tr.pts[1]);
    ctx.moveTo(cx, cy);
    for (let j = 1; j <= whole; j++) { [cx, cy] = toCanvas(tr.pts[2 * j], tr.pts[2 * j + 1]); ctx.lineTo(cx, cy); }
    if (last >= 0 && q < tr.t[last] && tr.v[last] !== 0 && tr.w[last] !== 0) {
      const dt = Math.min((q - tr.t0[last]) / Q, tr.moved[last]);
      const steps = Math.max(1, Math.ceil(Math.abs(tr.w[last] * dt) / (3 * Math.PI / 180)));
      for (let s = 1; s < steps; s++) {
        const pp = poseAt(tr.sx[last], tr.sy[last], tr.sth[last], tr.v[last], tr.w[last], dt * s / steps);
        [cx, cy] = toCanvas(pp[0], pp[1]); ctx.lineTo(cx, cy);
      }
    }
    [cx, cy] = toCanvas(p.x, p.y); ctx.lineTo(cx, cy);
    ctx.stroke();
    ctx.fillStyle = BUMP_COLOR;
    // A motion stopped by contact shows its bump from the moment it stopped.
    const done = last < 0 ? -1 : (q >= tr.t0[last] + tr.moved[last] * Q ? last : last - 1);
    for (let i = 0; i <= done; i++) {
      if (tr.state[3 * i + 2]) { const [bx, by] = toCanvas(tr.pose[3 * i], tr.pose[3 * i + 1]); ctx.fillRect(bx - 2, by - 2, 4, 4); }
    }
  }

  const ROBOT_SIZE = 12;  // pixels from the centre to the nose
  function drawRobot(tr, p) {
    const [cx, cy] = toCanvas(p.x, p.y);
    const c = Math.cos(p.th), s = -Math.sin(p.th);  // canvas y points down
    ctx.fillStyle = tr.color;
    ctx.beginPath();
    ctx.moveTo(cx + ROBOT_SIZE * c, cy + ROBOT_SIZE * s);
    ctx.lineTo(cx - 0.7 * ROBOT_SIZE * c - 0.7 * ROBOT_SIZE * s, cy - 0.7 * ROBOT_SIZE * s + 0.7 * ROBOT_SIZE * c);
    ctx.lineTo(cx - 0.7 * ROBOT_SIZE * c + 0.7 * ROBOT_SIZE * s, cy - 0.7 * ROBOT_SIZE * s - 0.7 * ROBOT_SIZE * c);
    ctx.closePath(); ctx.fill();
  }

  // ------------------------------------------------------------------ state and controls
  const ui = {
    play: document.getElementById("play"), speed: document.getElementById("speed"),
    slider: document.getElementById("slider"), track: document.getElementById("track"),
    listing: document.getElementById("listing"),
  };
  const S = { q: 0, playing: false, speed: Number(ui.speed.value), anchorWall: 0, anchorQ: 0, selected: 0, drawn: null };
  ui.slider.max = String(END / Q / TICKS_PER_S);

  function now() {
    if (!S.playing) return S.q;
    return Math.min(END, S.anchorQ + S.speed * (performance.now() - S.anchorWall) / 1000 * TICKS_PER_S * Q);
  }

  let lines = [];
  function showListing() {
    const tr = tracks[S.selected];
    ui.listing.textContent = "";
    lines = tr.listing.map(text => { const s = document.createElement("span"); s.textContent = text; ui.listing.appendChild(s); return s; });
    document.getElementById("note").textContent = tr.note || "";
    const r = tr.result;
    document.getElementById("ro-final").textContent =
      (tr.task ? `${tr.task}, ending at (${coord(r.x)}, ${coord(r.y)}); ` :
        `fitness ${r.fitness.toFixed(2)} at (${coord(r.x)}, ${coord(r.y)}); `) +
      // a wall-following task's fitness is not about the light: its line says what it counts
      (tr.task && tr.task.includes("along the walls") ? "" :
        (r.reached ? `reached the light at ${r.time_to_light_s.toFixed(2)} s` : "never reached the light")) +
      (r.halted ? `; halted at ${r.elapsed_s.toFixed(2)} s` : "; ran to the timer");
  }

  // A coordinate with two decimals; one that rounds to zero prints as 0.00, not -0.00
  // (a robot pressed on the wall y = 0 ends a hair below it), as cga simulate prints it.
  function coord(v) { const t = v.toFixed(2); return t === "-0.00" ? "0.00" : t; }
  function motorWord(m) { return m > 0 ? "forward" : (m < 0 ? "reverse" : "off"); }
  function fmtS(q) { return (q / Q / TICKS_PER_S).toFixed(2) + " s"; }

  // Scroll the listing (only the listing) so that the running line shows.
  function keepInView(el) {
    const box = ui.listing, top = el.offsetTop - box.offsetTop;
    if (top < box.scrollTop) box.scrollTop = top;
    else if (top + el.offsetHeight > box.scrollTop + box.clientHeight) box.scrollTop = top + el.offsetHeight - box.clientHeight;
  }

  let lit = -1;
  function render() {
    const q = now();
    S.q = q;
    ctx.drawImage(background, 0, 0);
    const poses = tracks.map(tr => poseOf(tr, q));
    tracks.forEach((tr, k) => { if (k !== S.selected) drawTrack(tr, q, poses[k]); });
    drawTrack(tracks[S.selected], q, poses[S.selected]);
    tracks.forEach((tr, k) => { if (k !== S.selected) drawRobot(tr, poses[k]); });
    drawRobot(tracks[S.selected], poses[S.selected]);
    const tr = tracks[S.selected], p = poses[S.selected], prog = programOf(tr, q);
    const m = p.motion >= 0 && q > 0 ? [tr.state[3 * p.motion], tr.state[3 * p.motion + 1]] : [0, 0];
    const stopped = p.motion >= 0 && q >= tr.t0[p.motion] + tr.moved[p.motion] * Q && tr.state[3 * p.motion + 2];
    const thDeg = ((p.th * 180 / Math.PI) % 360 + 360) % 360;
    const fitness = D.robot.max_fitness - (p.x * p.x + p.y * p.y);
    document.getElementById("ro-t").textContent = fmtS(q) + ` of ${fmtS(tr.end)}`;
    document.getElementById("ro-xy").textContent = `${coord(p.x)}, ${coord(p.y)}`;
    document.getElementById("ro-th").textContent = thDeg.toFixed(1) + " deg";
    document.getElementById("ro-light").textContent = prog.s1 === null ? "not read yet" : `${prog.s1} %, ${prog.s3} % (at ${fmtS(prog.lightAt)})`;
    document.getElementById("ro-bump").textContent = prog.bumper === null ? "not read yet" : `${prog.bumper ? "pressed" : "free"} (at ${fmtS(prog.bumpAt)})`;
    document.getElementById("ro-motors").textContent = `${motorWord(m[0])}, ${motorWord(m[1])}` + (stopped ? " (against an obstacle)" : "");
    const running = prog.gene < 0 ? "starting" : (prog.gene >= tr.lineOf.length ? "halted (motors off)" :
      tr.where ? `${tr.where[0]} ${prog.gene}, ${tr.where[1]} ${prog.index}` :
      `gene ${prog.gene}, ` + (prog.index < 6 ? `instruction ${prog.index}` : "loop back"));
    document.getElementById("ro-ins").textContent = running;
    document.getElementById("ro-fit").textContent = fitness.toFixed(2);
    if (lit !== prog.line) {
      if (lit >= 0 && lines[lit]) lines[lit].classList.remove("on");
      if (prog.line >= 0 && lines[prog.line]) { lines[prog.line].classList.add("on"); keepInView(lines[prog.line]); }
      lit = prog.line;
    }
    if (document.activeElement !== ui.slider) ui.slider.value = String(q / Q / TICKS_PER_S);
    S.drawn = { q, t_s: q / Q / TICKS_PER_S, x: p.x, y: p.y, th: p.th, heading_deg: thDeg, motors: m, fitness,
                gene: prog.gene, index: prog.index, line: prog.line, s1: prog.s1, s3: prog.s3, bumper: prog.bumper,
                poses: poses.map(pp => ({ x: pp.x, y: pp.y, th: pp.th })) };
    if (S.playing && q >= END) pause();
  }

  function frame() { if (S.playing) { render(); requestAnimationFrame(frame); } }
  function play() {
    if (S.playing) return;
    if (S.q >= END) S.q = 0;
    S.anchorQ = S.q; S.anchorWall = performance.now(); S.playing = true; ui.play.textContent = "Pause";
    requestAnimationFrame(frame);
  }
  function pause() { if (!S.playing) return; S.q = now(); S.playing = false; ui.play.textContent = "Play"; render(); }
  function seek(seconds) {
    let q = Math.max(0, Math.min(END, seconds * TICKS_PER_S * Q));
    if (Math.abs(q - Math.round(q)) < 1e-6) q = Math.round(q);  // a time given in seconds, to the quantum
    S.q = q; S.anchorQ = q; S.anchorWall = performance.now(); render();
  }
  function setSpeed(x) {
    S.anchorQ = now(); S.anchorWall = performance.now(); S.speed = x; ui.speed.value = String(x);
  }
  function select(k) { S.selected = k; ui.track.value = String(k); lit = -1; showListing(); render(); }

  ui.play.addEventListener("click", () => (S.playing ? pause() : play()));
  ui.speed.addEventListener("change", () => setSpeed(Number(ui.speed.value)));
  ui.slider.addEventListener("input", () => seek(Number(ui.slider.value)));
  ui.track.addEventListener("change", () => select(Number(ui.track.value)));
  const SPEEDS = [1, 10, 100];
  document.addEventListener("keydown", e => {
    if (e.target === ui.track || e.target === ui.speed) return;
    if (e.key === " ") { e.preventDefault(); S.playing ? pause() : play(); }
    else if (e.key === "ArrowRight" || e.key === "ArrowLeft") {
      e.preventDefault();
      const step = (e.shiftKey ? 10 : 1) * (e.key === "ArrowRight" ? 1 : -1);
      const was = S.playing; if (was) pause(); seek(S.q / Q / TICKS_PER_S + step); if (was) play();
    } else if (e.key === "ArrowUp" || e.key === "ArrowDown") {
      e.preventDefault();
      const i = SPEEDS.indexOf(S.speed) + (e.key === "ArrowUp" ? 1 : -1);
      setSpeed(SPEEDS[Math.max(0, Math.min(SPEEDS.length - 1, i))]);
    }
  });

  const legend = document.getElementById("legend");
  if (D.arena.shadows) {
    const sh = document.createElement("span"); sh.style.background = SHADOW_COLOR; legend.appendChild(sh);
    legend.appendChild(document.createTextNode("shadow (the light hidden)"));
  }
  tracks.forEach((tr, k) => {
    const o = document.createElement("option"); o.value = String(k); o.textContent = tr.name; ui.track.appendChild(o);
    const sw = document.createElement("span"); sw.style.background = tr.color; legend.appendChild(sw);
    legend.appendChild(document.createTextNode(tr.name));
  });
  if (tracks.length < 2) document.getElementById("track-label").style.display = "none";
  showListing();
  render();

  // For tests and scripts: the page's state, and its controls.
  window.cgaReplay = {
    state: () => ({ ...S.drawn, now_s: now() / Q / TICKS_PER_S, playing: S.playing, speed: S.speed,
                    selected: S.selected, end_s: END / Q / TICKS_PER_S }),
    seek, play, pause, setSpeed, select, toCanvas,
    colors: tracks.map(tr => tr.color),
  };
})();
