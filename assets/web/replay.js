// pivot's HTML replay: plays the maneuver whose samples pivot wrote into #pivot-data, with
// three.js (the global THREE, inlined above). Between samples it does what pivot's sampled
// timeline does: cubic Hermite in position, linear in fuel, the earlier sample's thrust.
// Every text from the scene is set as textContent: names are data, never markup.
(function () {
  'use strict';
  const D = JSON.parse(document.getElementById('pivot-data').textContent);

  function f32(b64) { return decode(b64, Float32Array, 4); }
  function f64(b64) { return decode(b64, Float64Array, 8); }
  function decode(b64, T, size) {
    const s = atob(b64 || '');
    const bytes = new Uint8Array(s.length);
    for (let i = 0; i < s.length; i++) bytes[i] = s.charCodeAt(i);
    return new T(bytes.buffer, 0, Math.floor(bytes.length / size));
  }

  const S = D.style;
  const N = D.names.length;
  const detail = D.detail;
  const ND = detail.length;
  const times = D.times;
  const K = times.length;
  const A = {
    pos: f32(D.positions), vel: f32(D.velocities), thrust: f32(D.thrust), fuel: f64(D.fuel),
    point: f64(D.rotation_point), pointVel: f64(D.rotation_point_velocity), axis: f32(D.axis),
    angle: f64(D.angle_turned), angleTotal: f64(D.angle_total), rot: f32(D.rotation_index),
    limiting: f32(D.limiting), phase: f32(D.phase),
  };
  const C = D.campaign && {
    retarget: f32(D.campaign.retarget), target: f32(D.campaign.target),
    boresight: f32(D.campaign.boresight),
  };
  const W = D.swarm && {
    base: f32(D.swarm.base), pose: f64(D.swarm.pose), each: f32(D.swarm.each),
  };
  const PHASES = ['spin-up', 'coast', 'spin-down', 'done'];
  const labelled = N <= S.label_limit;
  const slotOf = new Map(detail.map((i, j) => [i, j]));

  // ---- the state at time t --------------------------------------------------------------
  function bracket(t) {
    let lo = 0, hi = K - 1;
    if (t <= times[0]) return [0, 0, 0, 0];
    if (t >= times[K - 1]) return [K - 1, K - 1, 0, 0];
    while (hi - lo > 1) { const m = (lo + hi) >> 1; if (times[m] <= t) lo = m; else hi = m; }
    const h = times[hi] - times[lo];
    return [lo, hi, h > 0 ? (t - times[lo]) / h : 0, h];
  }
  function hermite(P, V, a, b, s, h, c) {
    const s2 = s * s, s3 = s2 * s;
    return P[a + c] * (2 * s3 - 3 * s2 + 1) + V[a + c] * h * (s3 - 2 * s2 + s)
      + P[b + c] * (-2 * s3 + 3 * s2) + V[b + c] * h * (s3 - s2);
  }
  // Everything of the detailed spacecraft at t, local coordinates (m from D.origin).
  function stateAt(t) {
    const [a, b, s, h] = bracket(t);
    const same = A.rot[a] === A.rot[b];
    const pos = new Float64Array(ND * 3), fuel = new Float64Array(ND), thrust = new Float64Array(ND * 3);
    for (let j = 0; j < ND; j++) {
      const ia = (a * ND + j) * 3, ib = (b * ND + j) * 3;
      for (let c = 0; c < 3; c++) {
        pos[j * 3 + c] = hermite(A.pos, A.vel, ia, ib, s, h, c);
        thrust[j * 3 + c] = s < 1 ? A.thrust[ia + c] : A.thrust[ib + c];
      }
      const fa = A.fuel[a * ND + j], fb = A.fuel[b * ND + j];
      fuel[j] = fa + (fb - fa) * s;
    }
    // A new rotation's point and axis start at its first sample: hold the earlier ones.
    const point = [0, 1, 2].map((c) => same
      ? hermite(A.point, A.pointVel, a * 3, b * 3, s, h, c) : A.point[a * 3 + c]);
    const at = s < 1 || !same ? a : b;
    return {
      t, k: a, pos, fuel, thrust, point,
      axis: f3(A.axis, at),
      angle: same ? A.angle[a] + (A.angle[b] - A.angle[a]) * s : A.angle[a],
      angleTotal: A.angleTotal[at], rot: A.rot[at], limiting: A.limiting[at],
      phase: PHASES[A.phase[at]] || 'done',
      retarget: C ? C.retarget[at] : 0,
      target: C ? [0, 1, 2].map((c) => C.target[at * 3 + c]) : null,
      boresight: C ? [0, 1, 2].map((c) => C.boresight[at * 3 + c]) : null,
    };
  }
  // Every spacecraft's local position at t: the detailed ones, or a swarm's whole set.
  function allPositions(t, st) {
    if (!W) return st.pos;
    const out = new Float64Array(N * 3);
    const o = D.origin;
    if (W.pose.length) {
      const [a, b, s] = bracket(t);
      const qa = new THREE.Quaternion(...W.pose.slice(a * 7, a * 7 + 4));
      const qb = new THREE.Quaternion(...W.pose.slice(b * 7, b * 7 + 4));
      const q = qa.slerp(qb, s);
      const tr = [4, 5, 6].map((c) => W.pose[a * 7 + c] + (W.pose[b * 7 + c] - W.pose[a * 7 + c]) * s);
      const v = new THREE.Vector3();
      for (let i = 0; i < N; i++) {
        v.set(W.base[i * 3] + o[0], W.base[i * 3 + 1] + o[1], W.base[i * 3 + 2] + o[2]).applyQuaternion(q);
        out[i * 3] = v.x + tr[0] - o[0]; out[i * 3 + 1] = v.y + tr[1] - o[1]; out[i * 3 + 2] = v.z + tr[2] - o[2];
      }
    } else {
      const [a, b, s] = bracket(t);
      const m = Math.floor(a / D.swarm.stride), M = W.each.length / (N * 3);
      const m1 = Math.min(m + 1, M - 1);
      const ta = times[Math.min(m * D.swarm.stride, K - 1)], tb = times[Math.min(m1 * D.swarm.stride, K - 1)];
      const u = tb > ta ? Math.min(Math.max((t - ta) / (tb - ta), 0), 1) : 0;
      for (let i = 0; i < N * 3; i++) out[i] = W.each[m * N * 3 + i] + (W.each[m1 * N * 3 + i] - W.each[m * N * 3 + i]) * u;
      void b; void s;
    }
    for (const [i, j] of slotOf) { for (let c = 0; c < 3; c++) out[i * 3 + c] = st.pos[j * 3 + c]; }
    return out;
  }

  // ---- the 3-D scene ----------------------------------------------------------------------
  const view = document.getElementById('view');
  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(Math.min(window.devicePixelRatio || 1, 2));
  renderer.setClearColor(new THREE.Color().setRGB(...S.background, 'srgb'), 1);
  view.insertBefore(renderer.domElement, view.firstChild);
  const scene = new THREE.Scene();
  const R = S.radius, rs = S.sphere_radius;
  const camera = new THREE.PerspectiveCamera(38, 1, R * 1e-3, R * 200);
  camera.up.set(...unitOr(f3(A.axis, 0), [0, 0, 1]));
  const controls = new THREE.OrbitControls(camera, renderer.domElement);
  controls.enableDamping = false;
  scene.add(new THREE.AmbientLight(0xffffff, 0.55));
  const sun = new THREE.DirectionalLight(0xffffff, 2.2);
  scene.add(sun);
  const rgb = (c, k = 1) => new THREE.Color().setRGB(c[0] * k, c[1] * k, c[2] * k, 'srgb');
  const layers = {};
  function group(name, on = true) { const g = new THREE.Group(); g.visible = on; scene.add(g); layers[name] = g; return g; }
  function f3(arr, k) { return [arr[k * 3], arr[k * 3 + 1], arr[k * 3 + 2]]; }
  function unitOr(v, d) { const n = Math.hypot(...v); return n > 1e-12 ? v.map((x) => x / n) : d; }

  // Grid in the plane of the first rotation, through the formation's centre at t = 0.
  const grid = group('grid');
  {
    const cells = Math.max(2, Math.round((R * 2.4) / S.grid_spacing));
    const g = new THREE.GridHelper(cells * S.grid_spacing, cells, rgb(S.grid), rgb(S.grid));
    g.material.transparent = true; g.material.opacity = 0.28;
    g.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), new THREE.Vector3(...unitOr(f3(A.axis, 0), [0, 0, 1])));
    grid.add(g);
  }
  const bodies = group('bodies');
  // A swarm's bodies are small on screen: few facets keep a software rasteriser interactive.
  const sphere = W ? new THREE.SphereGeometry(rs, 8, 6) : new THREE.SphereGeometry(rs, 24, 16);
  const cloud = W && D.swarm.cloud;
  let mesh = null, points = null;
  const detailMeshes = [];
  if (!W) {
    for (let j = 0; j < ND; j++) {
      const m = new THREE.Mesh(sphere, new THREE.MeshStandardMaterial({ color: rgb(D.colors[detail[j]]), roughness: 0.45, metalness: 0.1 }));
      bodies.add(m); detailMeshes.push(m);
    }
  } else if (!cloud) {
    mesh = new THREE.InstancedMesh(sphere, new THREE.MeshStandardMaterial({ roughness: 0.5 }), N);
    for (let i = 0; i < N; i++) mesh.setColorAt(i, rgb(D.colors[i]));
    mesh.instanceMatrix.setUsage(THREE.DynamicDrawUsage);
    bodies.add(mesh);
  } else {
    const g = new THREE.BufferGeometry();
    g.setAttribute('position', new THREE.BufferAttribute(new Float32Array(N * 3), 3).setUsage(THREE.DynamicDrawUsage));
    const col = new Float32Array(N * 3);
    for (let i = 0; i < N; i++) { const c = rgb(D.colors[i]); col[i * 3] = c.r; col[i * 3 + 1] = c.g; col[i * 3 + 2] = c.b; }
    g.setAttribute('color', new THREE.BufferAttribute(col, 3));
    points = new THREE.Points(g, new THREE.PointsMaterial({ size: 2, sizeAttenuation: false, vertexColors: true }));
    bodies.add(points);
    for (let j = 0; j < ND; j++) {
      const m = new THREE.Mesh(sphere, new THREE.MeshStandardMaterial({ color: rgb(D.colors[detail[j]]) }));
      m.scale.setScalar(2.5); bodies.add(m); detailMeshes.push(m);
    }
  }
  // The limiting spacecraft's ring.
  const ring = new THREE.Mesh(new THREE.RingGeometry(rs * 1.45, rs * 1.62, 48),
    new THREE.MeshBasicMaterial({ color: 0xffd23a, transparent: true, opacity: 0.9, depthTest: false }));
  bodies.add(ring);

  // Start and end ghosts (a campaign's: of the retarget under way).
  const ghosts = group('ghosts', labelled);
  const ghostPairs = [];
  if (labelled) {
    for (let j = 0; j < ND; j++) {
      const c = D.colors[detail[j]];
      const start = new THREE.Mesh(sphere, new THREE.MeshBasicMaterial({ color: rgb(c, 0.55), transparent: true, opacity: 0.35, depthWrite: false }));
      start.position.set(...f3(A.pos, j));
      const end = new THREE.Mesh(new THREE.RingGeometry(rs * 0.9, rs, 40), new THREE.MeshBasicMaterial({ color: rgb(c), transparent: true, opacity: 0.6, depthWrite: false }));
      end.position.set(...f3(A.pos, (K - 1) * ND + j));
      end.userData.billboard = true;
      ghosts.add(start, end);
      ghostPairs.push([start, end]);
    }
  }

  // Trails: each detailed spacecraft's sampled path, drawn up to t (a campaign's: this retarget).
  const trails = group('trails');
  const trailLines = [];
  for (let j = 0; j < ND; j++) {
    const g = new THREE.BufferGeometry();
    const p = new Float32Array((K + 1) * 3);
    for (let k = 0; k < K; k++) for (let c = 0; c < 3; c++) p[k * 3 + c] = A.pos[(k * ND + j) * 3 + c];
    g.setAttribute('position', new THREE.BufferAttribute(p, 3).setUsage(THREE.DynamicDrawUsage));
    const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color: rgb(D.colors[detail[j]]), transparent: true, opacity: 0.75 }));
    l.frustumCulled = false; trails.add(l); trailLines.push(l);
  }
  const rotStart = [0];
  for (let k = 1; k < K; k++) rotStart.push(A.rot[k] === A.rot[k - 1] ? rotStart[k - 1] : k);
  // The sample that ends each sample's rotation: the next one's first (the formation is at rest
  // there), or the last.
  const rotEnd = new Array(K).fill(K - 1);
  for (let k = K - 2; k >= 0; k--) rotEnd[k] = A.rot[k + 1] === A.rot[k] ? rotEnd[k + 1] : k + 1;

  // Rotation axis, point, its ring and (a moving point) its path.
  const axisGroup = group('axis');
  const axisLine = new THREE.Line(new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3)),
    new THREE.LineBasicMaterial({ color: rgb(S.axis) }));
  axisLine.frustumCulled = false; axisGroup.add(axisLine);
  const pointGroup = group('point');
  const pointBall = new THREE.Mesh(new THREE.SphereGeometry(rs * 0.45, 20, 12), new THREE.MeshBasicMaterial({ color: rgb(S.point) }));
  const pointRing = new THREE.Mesh(new THREE.TorusGeometry(rs * 1.2, rs * 0.07, 8, 48), new THREE.MeshBasicMaterial({ color: rgb(S.point) }));
  pointGroup.add(pointBall, pointRing);
  const pointMoves = !C && (() => { for (let k = 1; k < K; k++) if (Math.hypot(A.point[k * 3] - A.point[0], A.point[k * 3 + 1] - A.point[1], A.point[k * 3 + 2] - A.point[2]) > 1e-3 * R) return true; return false; })();
  if (pointMoves) {
    const g = new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(Float32Array.from(A.point), 3));
    const l = new THREE.Line(g, new THREE.LineBasicMaterial({ color: rgb(S.path), transparent: true, opacity: 0.8 }));
    l.frustumCulled = false; pointGroup.add(l);
  }

  // Thrust arrows: length proportional to the square root of the thrust, as the renderer's.
  const thrustGroup = group('thrust');
  const arrows = [];
  const cone = new THREE.ConeGeometry(rs * 0.28, rs * 0.8, 12);
  for (let j = 0; j < ND; j++) {
    const shaft = new THREE.Line(new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3)),
      new THREE.LineBasicMaterial({ color: rgb(S.thrust), transparent: true, opacity: S.thrust[3] }));
    shaft.frustumCulled = false;
    const head = new THREE.Mesh(cone, new THREE.MeshBasicMaterial({ color: rgb(S.thrust) }));
    thrustGroup.add(shaft, head); arrows.push([shaft, head]);
  }

  // A campaign's target marker and boresight.
  const targetGroup = group('target', !!C);
  let targetMark = null, boreLine = null, boreHead = null;
  if (C) {
    targetMark = new THREE.Mesh(new THREE.TorusGeometry(R * 0.06, R * 0.006, 8, 40), new THREE.MeshBasicMaterial({ color: rgb(S.target) }));
    targetMark.userData.billboard = true;
    boreLine = new THREE.Line(new THREE.BufferGeometry().setAttribute('position', new THREE.BufferAttribute(new Float32Array(6), 3)), new THREE.LineBasicMaterial({ color: rgb(S.boresight) }));
    boreLine.frustumCulled = false;
    boreHead = new THREE.Mesh(new THREE.ConeGeometry(R * 0.018, R * 0.05, 12), new THREE.MeshBasicMaterial({ color: rgb(S.boresight) }));
    targetGroup.add(targetMark, boreLine, boreHead);
  }

  // ---- overlay: labels, caption, fuel, legend ------------------------------------------------
  const labelBox = document.getElementById('labels');
  const labels = [];
  function el(tag, cls, text) { const e = document.createElement(tag); if (cls) e.className = cls; if (text !== undefined) e.textContent = text; return e; }
  if (labelled || W) {
    const shown = labelled ? detail : [];
    for (const i of shown) { const e = el('div', 'label', D.names[i]); e.style.color = '#' + rgb(D.colors[i]).getHexString('srgb'); labelBox.appendChild(e); labels.push([i, e]); }
  }
  const pointLabel = el('div', 'label point', 'rotation point');
  labelBox.appendChild(pointLabel);
  document.getElementById('cap-title').textContent = D.scene;
  document.getElementById('cap-title').title = D.scene;
  document.title = D.scene + ' · pivot replay';
  const capT = document.getElementById('cap-t'), capPhi = document.getElementById('cap-phi');
  const capPhase = document.getElementById('cap-phase'), capSet = document.getElementById('cap-settings');
  const rotations = Math.max(1, D.rotation_boundaries.length - 1);
  const hex = (c) => '#' + rgb(c).getHexString('srgb');
  const phaseColor = (p) => hex(S.phase_colors[Math.max(0, PHASES.indexOf(p))]);

  function thousands(x) {
    if (!isFinite(x)) return '–';
    const d = Math.round(Math.abs(x)).toString();
    let out = '';
    for (let i = 0; i < d.length; i++) { if (i > 0 && (d.length - i) % 3 === 0) out += '\u2009'; out += d[i]; }
    return (x < 0 ? '-' : '') + out;
  }
  // The renderer's fuel text: the used part to two significant digits, the tank in kg, g or mg.
  function fuelText(fuel, initial, compact) {
    if (!(isFinite(fuel) && isFinite(initial) && initial > 0)) return (isFinite(fuel) ? fuel.toFixed(3) : '–') + ' kg';
    const used = Math.min(Math.max((initial - fuel) / initial, 0), 1);
    const pd = used <= 0 || used >= 0.1 ? 0 : Math.min(Math.max(Math.ceil(-Math.log10(used * 100)) + 1, 1), 3);
    const pct = (100 * fuel / initial).toFixed(pd) + ' %';
    if (compact) return pct;
    const [scale, unit] = initial >= 1 ? [1, 'kg'] : initial >= 1e-3 ? [1e3, 'g'] : [1e6, 'mg'];
    const whole = Math.max(Math.floor(Math.log10(Math.abs(initial * scale))), 0) + 1;
    const dec = Math.min(Math.max(pd + 2, Math.max(3 - whole, 0)), 6);
    return (fuel * scale).toFixed(dec) + ' ' + unit + ' ' + pct;
  }
  function fuelColor(frac) {
    const f = Math.min(Math.max(frac, 0), 1);
    const st = S.fuel_stops;
    for (let w = 0; w + 1 < st.length; w++) {
      const [a, ca] = st[w], [b, cb] = st[w + 1];
      if (f <= b) { const u = (f - a) / (b - a); return hex(ca.map((x, c) => x + (cb[c] - x) * u)); }
    }
    return hex(st[st.length - 1][1]);
  }
  const FUEL_ROWS = 6;
  const fuelBox = document.getElementById('fuel-rows'), fuelMore = document.getElementById('fuel-more');
  const rows = [];
  for (let r = 0; r < Math.min(ND, FUEL_ROWS); r++) {
    const row = el('div', 'fuel-row'), line = el('div', 'line'), name = el('span', 'name'), value = el('span', 'value mono');
    const dot = el('span', 'dot'), bar = el('div', 'bar'), fill = el('div', 'fill'), reserve = el('div', 'reserve');
    const label = el('span');
    name.append(dot, label); line.append(name, value); bar.append(fill);
    if (C) bar.append(reserve);
    row.append(line, bar); fuelBox.appendChild(row);
    rows.push({ row, dot, label, value, fill, reserve });
  }
  function paintFuel(st) {
    let order = [...Array(ND).keys()];
    if (ND > FUEL_ROWS) order.sort((x, y) => st.fuel[x] / D.initial_fuel[detail[x]] - st.fuel[y] / D.initial_fuel[detail[y]]);
    rows.forEach((r, idx) => {
      const j = order[idx], i = detail[j], f0 = D.initial_fuel[i], fu = st.fuel[j];
      const dry = !(fu > 0);
      r.row.classList.toggle('dry', dry);
      r.dot.style.background = hex(D.colors[i]);
      r.label.textContent = D.names[i] + (st.limiting === i && N > 1 ? ' ★' : '');
      r.value.textContent = dry ? 'DRY' : fuelText(fu, f0, ND > FUEL_ROWS);
      const frac = f0 > 0 ? fu / f0 : 0;
      r.fill.style.width = (100 * Math.min(Math.max(frac, 0), 1)) + '%';
      r.fill.style.background = fuelColor(frac);
      if (C && f0 > 0) r.reserve.style.left = (100 * Math.min(D.campaign.reserve / f0, 1)) + '%';
    });
    if (ND > FUEL_ROWS) {
      const fr = [...st.fuel].map((x, j) => x / D.initial_fuel[detail[j]]).sort((a, b) => a - b);
      const med = fr[fr.length >> 1] * 100;
      fuelMore.textContent = '+' + thousands(N - FUEL_ROWS) + ' more · median ' + med.toFixed(3) + ' %' + (W ? ' (of ' + thousands(ND) + ' sampled)' : '');
    }
  }
  function paintCaption(st) {
    capT.textContent = thousands(st.t) + ' s / ' + thousands(D.duration) + ' s';
    const deg = (x) => (x * 180 / Math.PI);
    capPhi.textContent = deg(st.angle).toFixed(1).padStart(6) + '° / ' + deg(st.angleTotal).toFixed(1) + '°';
    capPhase.textContent = st.phase;
    capPhase.style.background = phaseColor(st.phase);
    let line = D.settings;
    if (C) line = 'retarget ' + st.retarget + '/' + D.campaign.retargets + ' · ' + D.campaign.strategy + '  ·  ' + line;
    else if (rotations > 1) line += '  ·  rotation ' + (st.rot + 1) + '/' + rotations;
    capSet.textContent = line;
    const strip = document.getElementById('cap-strip');
    drawPhases(strip, st.t);
  }
  function drawPhases(canvas, t) {
    const w = canvas.width = canvas.clientWidth || canvas.width, hgt = canvas.height;
    const g = canvas.getContext('2d');
    g.clearRect(0, 0, w, hgt);
    const T = D.duration || 1;
    for (const [a, b, p] of D.phases) { g.fillStyle = phaseColor(p); g.fillRect(Math.floor(a / T * w), 0, Math.max(1, Math.ceil((b - a) / T * w)), hgt); }
    if (t !== undefined) { g.fillStyle = '#ffffff'; g.fillRect(Math.round(t / T * w) - 1, 0, 2, hgt); }
  }
  function legend() {
    const box = document.getElementById('legend');
    box.replaceChildren();
    const item = (color, text, on) => { if (!on) return; const s = el('span'); const sw = el('span', 'sw'); sw.style.background = color; s.append(sw, document.createTextNode(text)); box.appendChild(s); };
    item(hex(S.axis), 'rotation axis', layers.axis.visible);
    item(hex(S.point), pointMoves ? 'rotation point and its path' : 'rotation point', layers.point.visible);
    item(hex(S.target), 'target', !!C && layers.target.visible);
    item(hex(S.boresight), 'boresight', !!C && layers.target.visible);
    item('rgba(255,255,255,0.5)', 'start / end', labelled && layers.ghosts.visible);
    if (S.cloud_label) item('#6cc4f0', S.cloud_label, true);
    if (S.thrust_label) item(hex(S.thrust), S.thrust_label, layers.thrust.visible);
    if (S.grid_label) item(hex(S.grid), S.grid_label, layers.grid.visible);
  }

  // ---- one frame ----------------------------------------------------------------------------
  let now = 0, current = stateAt(0), centre = new THREE.Vector3();
  const v3 = (a, k = 0) => new THREE.Vector3(a[k], a[k + 1], a[k + 2]);
  function place(t) {
    now = Math.min(Math.max(t, 0), D.duration);
    const st = stateAt(now);
    current = st;
    const all = allPositions(now, st);
    for (let j = 0; j < detailMeshes.length; j++) detailMeshes[j].position.set(st.pos[j * 3], st.pos[j * 3 + 1], st.pos[j * 3 + 2]);
    if (mesh) {
      const m = new THREE.Matrix4();
      for (let i = 0; i < N; i++) { m.makeTranslation(all[i * 3], all[i * 3 + 1], all[i * 3 + 2]); mesh.setMatrixAt(i, m); }
      mesh.instanceMatrix.needsUpdate = true; mesh.computeBoundingSphere();
    }
    if (points) { const p = points.geometry.attributes.position; p.array.set(all); p.needsUpdate = true; points.geometry.computeBoundingSphere(); }
    // Centre of the formation (a campaign's camera follows it).
    const c = new THREE.Vector3();
    for (let j = 0; j < ND; j++) c.add(v3(st.pos, j * 3));
    centre = c.multiplyScalar(1 / Math.max(ND, 1));
    const lim = slotOf.get(st.limiting);
    ring.visible = lim !== undefined && N > 1;
    if (ring.visible) ring.position.copy(v3(st.pos, lim * 3));
    const ax = v3(st.axis).normalize(), pt = v3(st.point);
    axisLine.geometry.attributes.position.array.set([...pt.clone().addScaledVector(ax, -1.2 * R).toArray(), ...pt.clone().addScaledVector(ax, 1.2 * R).toArray()]);
    axisLine.geometry.attributes.position.needsUpdate = true;
    pointBall.position.copy(pt); pointRing.position.copy(pt);
    pointRing.quaternion.setFromUnitVectors(new THREE.Vector3(0, 0, 1), ax);
    const k = st.k, from = C ? rotStart[k] : 0;
    for (let j = 0; j < ND; j++) {
      const g = trailLines[j].geometry, p = g.attributes.position;
      p.array.set(st.pos.subarray(j * 3, j * 3 + 3), (k + 1) * 3);
      p.needsUpdate = true;
      g.setDrawRange(from, k + 2 - from);
    }
    for (let j = 0; j < ND; j++) {
      const [shaft, head] = arrows[j];
      const T = v3(st.thrust, j * 3), mag = T.length();
      const on = S.thrust_max > 0 && mag > S.thrust_max * 1e-4 && isFinite(mag);
      shaft.visible = head.visible = on;
      if (!on) continue;
      const len = S.arrow_scale * R * Math.sqrt(mag / S.thrust_max);
      const dir = T.normalize(), base = v3(st.pos, j * 3).addScaledVector(dir, rs * 1.05);
      const tip = base.clone().addScaledVector(dir, len);
      shaft.geometry.attributes.position.array.set([...base.toArray(), ...tip.toArray()]);
      shaft.geometry.attributes.position.needsUpdate = true;
      head.position.copy(tip); head.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), dir);
    }
    if (C) {
      const tg = v3(st.target).normalize(), bs = v3(st.boresight).normalize();
      targetMark.position.copy(centre).addScaledVector(tg, S.target_reach * R);
      const tip = centre.clone().addScaledVector(bs, S.target_reach * R * 0.9);
      boreLine.geometry.attributes.position.array.set([...centre.toArray(), ...tip.toArray()]);
      boreLine.geometry.attributes.position.needsUpdate = true;
      boreHead.position.copy(tip); boreHead.quaternion.setFromUnitVectors(new THREE.Vector3(0, 1, 0), bs);
    }
    if (C) {
      grid.position.copy(centre);
      ghostPairs.forEach(([start, end], j) => {
        start.position.set(...f3(A.pos, rotStart[k] * ND + j));
        end.position.set(...f3(A.pos, rotEnd[k] * ND + j));
      });
    }
    paintCaption(st); paintFuel(st);
    dirty = true;
    timeInput.value = String(now / (D.duration || 1));
    drawTicks();
  }
  function draw() {
    const w = view.clientWidth, h = view.clientHeight;
    if (renderer.domElement.width !== Math.floor(w * renderer.getPixelRatio()) || renderer.domElement.height !== Math.floor(h * renderer.getPixelRatio())) {
      renderer.setSize(w, h, false); camera.aspect = w / Math.max(h, 1); camera.updateProjectionMatrix();
    }
    sun.position.copy(camera.position).add(new THREE.Vector3(R, R, R));
    scene.traverse((o) => { if (o.userData.billboard) o.quaternion.copy(camera.quaternion); });
    ring.quaternion.copy(camera.quaternion);
    renderer.render(scene, camera);
    const put = (e, p) => {
      const q = p.clone().project(camera);
      const vis = q.z < 1 && Math.abs(q.x) < 1.05 && Math.abs(q.y) < 1.05;
      e.style.display = vis ? '' : 'none';
      if (vis) { e.style.left = ((q.x + 1) / 2 * w) + 'px'; e.style.top = ((1 - q.y) / 2 * h) + 'px'; }
    };
    for (const [i, e] of labels) {
      const j = slotOf.get(i);
      e.textContent = D.names[i] + (current.limiting === i && N > 1 ? ' ★' : '');
      e.style.display = layers.labels.visible ? '' : 'none';
      if (layers.labels.visible) put(e, v3(current.pos, j * 3).add(new THREE.Vector3(rs, 0, 0).applyQuaternion(camera.quaternion)));
    }
    pointLabel.style.display = layers.point.visible && layers.labels.visible ? '' : 'none';
    if (layers.point.visible && layers.labels.visible) put(pointLabel, v3(current.point).add(new THREE.Vector3(rs * 1.4, 0, 0).applyQuaternion(camera.quaternion)));
  }

  // ---- camera -------------------------------------------------------------------------------
  function frameAll() {
    const ax = new THREE.Vector3(...unitOr(f3(A.axis, 0), [0, 0, 1]));
    const side = Math.abs(ax.z) < 0.9 ? new THREE.Vector3(0, 0, 1) : new THREE.Vector3(1, 0, 0);
    const e1 = side.clone().cross(ax).normalize();
    const dist = R / Math.sin((camera.fov * Math.PI / 180) / 2) * 1.05;
    const elev = 35 * Math.PI / 180, az = -60 * Math.PI / 180;
    const e2 = ax.clone().cross(e1);
    const dir = e1.clone().multiplyScalar(Math.cos(elev) * Math.cos(az)).addScaledVector(e2, Math.cos(elev) * Math.sin(az)).addScaledVector(ax, Math.sin(elev));
    const c = C ? centre.clone() : new THREE.Vector3();
    controls.target.copy(c);
    camera.position.copy(c).addScaledVector(dir, dist);
    camera.up.copy(ax);
    camera.updateProjectionMatrix(); controls.update();
    dirty = true;
  }
  let followed = null;
  function follow() {
    if (!C) return;
    if (followed) { const d = centre.clone().sub(followed); camera.position.add(d); controls.target.add(d); controls.update(); }
    followed = centre.clone();
  }

  // ---- controls -----------------------------------------------------------------------------
  const timeInput = document.getElementById('time');
  const ticks = document.getElementById('ticks');
  function drawTicks() {
    drawPhases(ticks);
    if (!C) return;
    const g = ticks.getContext('2d'), w = ticks.width, T = D.duration || 1;
    g.fillStyle = 'rgba(232,236,244,0.55)';
    const bounds = D.rotation_boundaries, every = Math.max(1, Math.ceil(bounds.length / w));
    for (let r = 0; r < bounds.length; r += every) g.fillRect(Math.round(bounds[r] / T * w), 0, 1, 4);
  }
  const base = (D.duration || 1) / 20;
  const speed = document.getElementById('speed');
  for (const m of [0.25, 0.5, 1, 2, 4, 10]) { const o = el('option', '', thousands(base * m) + ' s/s'); o.value = String(base * m); if (m === 1) o.selected = true; speed.appendChild(o); }
  const playButton = document.getElementById('play');
  let playing = false, last = null;
  function setPlaying(on) { playing = on; last = null; playButton.textContent = on ? '❚❚' : '▶'; if (on && now >= D.duration) place(0); }
  playButton.addEventListener('click', () => setPlaying(!playing));
  document.getElementById('frame-all').addEventListener('click', () => { frameAll(); followed = centre.clone(); });
  timeInput.addEventListener('input', () => { place(Number(timeInput.value) * D.duration); follow(); });
  function step(dir, n) {
    const [a, b] = bracket(now);
    let k = dir > 0 ? (times[a] > now ? a : b === a ? a + 1 : b) : (times[a] < now ? a : a - 1);
    k += dir * (n - 1);
    place(times[Math.min(Math.max(k, 0), K - 1)]); follow();
  }
  window.addEventListener('keydown', (e) => {
    if (e.target && e.target.tagName === 'SELECT') return;
    if (e.code === 'Space') { e.preventDefault(); setPlaying(!playing); }
    else if (e.code === 'ArrowRight') { e.preventDefault(); step(1, e.shiftKey ? 10 : 1); }
    else if (e.code === 'ArrowLeft') { e.preventDefault(); step(-1, e.shiftKey ? 10 : 1); }
  });
  const layerBox = document.getElementById('layers');
  for (const [name, text] of [['trails', 'trails'], ['thrust', 'thrust'], ['ghosts', 'start/end'], ['axis', 'axis'], ['point', 'point'], ['grid', 'grid'], ['labels', 'names'], ['target', 'target']]) {
    if (name === 'target' && !C) continue;
    if (name === 'ghosts' && !labelled) continue;
    if (name === 'labels') layers.labels = { visible: labelled };
    if (name === 'labels' && !labelled) continue;
    const l = el('label'), box = el('input');
    box.type = 'checkbox'; box.checked = layers[name].visible;
    box.addEventListener('change', () => { layers[name].visible = box.checked; legend(); dirty = true; });
    l.append(box, document.createTextNode(' ' + text)); layerBox.appendChild(l);
  }
  if (!layers.labels) layers.labels = { visible: false };

  // Frames are drawn when something changed: time, the camera, a layer or the window's size.
  let dirty = true;
  controls.addEventListener('change', () => { dirty = true; });
  window.addEventListener('resize', () => { dirty = true; });
  function loop(ts) {
    if (playing) {
      if (last !== null) {
        const t = now + (ts - last) / 1000 * Number(speed.value);
        place(t); follow();
        if (t >= D.duration) setPlaying(false);
      }
      last = ts;
    }
    if (dirty) { dirty = false; draw(); }
    requestAnimationFrame(loop);
  }

  // ---- the page API -------------------------------------------------------------------------
  function frame() { return new Promise((res) => requestAnimationFrame(() => { draw(); res(); })); }
  window.pivot = {
    duration: D.duration,
    times: times.slice(),
    seek(t) { place(Number(t)); follow(); return frame(); },
    state() {
      const o = D.origin, all = allPositions(now, current);
      const positions = [];
      for (let i = 0; i < N; i++) positions.push([all[i * 3] + o[0], all[i * 3 + 1] + o[1], all[i * 3 + 2] + o[2]]);
      const fuel = W ? Array.from(current.fuel) : detail.map((_, j) => current.fuel[j]);
      return {
        t: now, names: D.names.slice(), positions,
        rotation_point: current.point.map((x, c) => x + o[c]),
        fuel, fuel_of: detail.slice(), phase: current.phase,
        retarget: C ? current.retarget : null,
      };
    },
    play() { setPlaying(true); },
    pause() { setPlaying(false); },
  };

  place(0); frameAll(); followed = centre.clone(); legend();
  requestAnimationFrame(loop);
})();
