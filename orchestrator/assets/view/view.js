// The 3-D view of one run. Everything it shows was computed by the orchestrator
// (orchestrator/src/results/view): arm points per frame, paths, curves. Units: m, s, world
// frame (x along the table, y across, z up). URL hash (joined by &): t=<s> shows that time, play
// plays from the start, speed=<factor> sets the playback speed (simulated s per real s),
// size=<w>x<h> gives the 3-D canvas a fixed size in CSS px (screenshots of the same framing at
// any window size).
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const data = JSON.parse(document.getElementById('view-data').textContent);
const status = { ready: false, errors: window.viewErrors, frame: 0, frame_count: data.frame_count,
                 time_s: 0, playing: false, played_to_end: false, points: [] };

function floats(b64) {
  if (!b64) return new Float32Array(0);
  const bin = atob(b64);
  const bytes = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) bytes[i] = bin.charCodeAt(i);
  return new Float32Array(bytes.buffer);
}

const frameTimes = floats(data.frame_times_s);
const sceneDiv = document.getElementById('scene');
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio);
sceneDiv.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0xf4f4f2);
const camera = new THREE.PerspectiveCamera(40, 1, 0.05, 50);
camera.up.set(0, 0, 1);
scene.add(new THREE.HemisphereLight(0xffffff, 0x888888, 2.0));
const sun = new THREE.DirectionalLight(0xffffff, 1.5);
sun.position.set(2, -3, 5);
scene.add(sun);

const Y_AXIS = new THREE.Vector3(0, 1, 0);
// Places a Y-aligned mesh (capsule, cylinder) on the segment a-b.
function placeOnSegment(mesh, a, b) {
  const d = new THREE.Vector3().subVectors(b, a);
  const len = d.length();
  mesh.position.copy(a).addScaledVector(d, 0.5);
  if (len > 1e-9) mesh.quaternion.setFromUnitVectors(Y_AXIS, d.divideScalar(len));
}

// The scenario's environment: floor, boxes (table), capsules (patient), isocentre.
const env = data.environment;
const floorZ = env && env.floor_z_world_m != null ? env.floor_z_world_m : 0;
const grid = new THREE.GridHelper(6, 30, 0xbbbbbb, 0xdddddd);
grid.rotation.x = Math.PI / 2;
grid.position.z = floorZ;
scene.add(grid);
if (env) {
  for (const b of env.boxes) {
    const m = new THREE.Mesh(new THREE.BoxGeometry(...b.size_m),
      new THREE.MeshStandardMaterial({ color: 0x9aa3ad, roughness: 0.8 }));
    m.position.set(...b.center_world_m);
    // URDF roll-pitch-yaw: R = Rz(yaw) Ry(pitch) Rx(roll), three.js order 'ZYX'.
    m.rotation.set(b.rpy_world_rad[0], b.rpy_world_rad[1], b.rpy_world_rad[2], 'ZYX');
    scene.add(m);
  }
  for (const c of env.capsules) {
    const a = new THREE.Vector3(...c.a_world_m), b = new THREE.Vector3(...c.b_world_m);
    const m = new THREE.Mesh(new THREE.CapsuleGeometry(c.radius_m, a.distanceTo(b), 8, 24),
      new THREE.MeshStandardMaterial({ color: 0xe9c9a8, roughness: 0.9, transparent: true, opacity: 0.85 }));
    placeOnSegment(m, a, b);
    scene.add(m);
  }
  if (env.isocentre_world_m) {
    const iso = new THREE.Mesh(new THREE.SphereGeometry(0.012, 16, 12),
      new THREE.MeshBasicMaterial({ color: 0xd01010 }));
    iso.position.set(...env.isocentre_world_m);
    scene.add(iso);
  }
}

function pathLine(b64, colour, dashed) {
  const p = floats(b64);
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(p, 3));
  const mat = dashed
    ? new THREE.LineDashedMaterial({ color: colour, dashSize: 0.01, gapSize: 0.008 })
    : new THREE.LineBasicMaterial({ color: colour });
  const line = new THREE.Line(g, mat);
  if (dashed) line.computeLineDistances();
  scene.add(line);
}

// The arms: a capsule per segment between consecutive points (base, joint frames, flange),
// a thinner one from the flange to the tool (the bracket), and the tool volume at the tool frame.
const robots = data.robots.map((r, index) => {
  const frames = floats(r.frames);
  const stride = r.points_per_frame * 3 + 4;
  const colour = new THREE.Color(r.colour);
  const material = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.55 });
  const joint = new THREE.MeshStandardMaterial({ color: colour.clone().multiplyScalar(0.7), roughness: 0.5 });
  const point = (f, i) => new THREE.Vector3(frames[f * stride + 3 * i], frames[f * stride + 3 * i + 1], frames[f * stride + 3 * i + 2]);
  const links = [];
  for (let i = 0; i + 1 < r.points_per_frame; i++) {
    const bracket = i + 2 === r.points_per_frame;
    const radius = bracket ? 0.35 * r.link_radius_m : r.link_radius_m;
    const len = point(0, i).distanceTo(point(0, i + 1));
    const m = new THREE.Mesh(new THREE.CapsuleGeometry(radius, len, 6, 20), bracket ? joint : material);
    scene.add(m);
    links.push(m);
  }
  const tool = new THREE.Group();
  const role = data.beam ? (data.beam[0] === index ? 'source' : data.beam[1] === index ? 'detector' : '') : '';
  const toolMaterial = new THREE.MeshStandardMaterial({ color: 0x444444, roughness: 0.4 });
  if (role === 'detector') {
    const panel = new THREE.Mesh(new THREE.BoxGeometry(0.24, 0.24, 0.03), toolMaterial);
    panel.position.z = -0.015;
    tool.add(panel);
  } else {
    // Source (or any tool): a housing behind the tool point, along the tool's -z.
    const housing = new THREE.Mesh(new THREE.CylinderGeometry(0.06, 0.045, 0.12, 24), toolMaterial);
    housing.rotation.x = Math.PI / 2;
    housing.position.z = -0.06;
    tool.add(housing);
  }
  scene.add(tool);
  // A pedestal from the floor to a raised base (the scene gives none; the base must stand on something).
  const base = point(0, 0);
  if (base.z - floorZ > 0.05) {
    const pedestal = new THREE.Mesh(new THREE.CylinderGeometry(0.1, 0.12, base.z - floorZ, 24),
      new THREE.MeshStandardMaterial({ color: 0x6b6f75, roughness: 0.7 }));
    placeOnSegment(pedestal, new THREE.Vector3(base.x, base.y, floorZ), base);
    scene.add(pedestal);
  }
  pathLine(r.actual_path_world_m, r.colour, false);
  if (r.intended_path_world_m) pathLine(r.intended_path_world_m, 0x222222, true);
  return { r, frames, stride, point, links, tool, role };
});

let beam = null;
const beamDefined = floats(data.beam_defined);
if (data.beam) {
  beam = new THREE.Mesh(new THREE.CylinderGeometry(0.004, 0.004, 1, 12),
    new THREE.MeshBasicMaterial({ color: 0xf0c000, transparent: true, opacity: 0.8 }));
  scene.add(beam);
}

// Camera: orbiting the isocentre (else the bases' centre), far enough for every arm point.
const target = new THREE.Vector3();
if (env && env.isocentre_world_m) target.set(...env.isocentre_world_m).add(new THREE.Vector3(0, 0, -0.3));
else if (robots.length) {
  for (const rb of robots) target.add(rb.point(0, 0));
  target.divideScalar(robots.length);
  target.z += 0.4;
}
let reach = 0.8;
for (const rb of robots)
  for (let f = 0; f < data.frame_count; f += Math.max(1, Math.floor(data.frame_count / 20)))
    for (let i = 0; i < rb.r.points_per_frame; i++) reach = Math.max(reach, rb.point(f, i).distanceTo(target));
camera.position.copy(target).add(new THREE.Vector3(1.0, -0.4, 0.7).normalize().multiplyScalar(3.6 * reach));
const controls = new OrbitControls(camera, renderer.domElement);
controls.target.copy(target);
controls.update();

// Charts beside the scene, one canvas per panel, the current time as a cursor.
const side = document.getElementById('side');
const charts = data.panels.map(p => {
  const canvas = document.createElement('canvas');
  side.appendChild(canvas);
  const curves = p.curves.map(c => ({ label: c.label, t: floats(c.t), v: floats(c.v) }));
  return { p, canvas, curves, background: null };
});
const CURVE_COLOURS = ['#e8742c', '#2f6fd6', '#3aa655', '#a23ad6', '#8c564b', '#17becf'];
const t0 = frameTimes[0], t1 = frameTimes[frameTimes.length - 1] > t0 ? frameTimes[frameTimes.length - 1] : t0 + 1;

// A tick spacing of 1, 2 or 5 times a power of ten, near `raw`.
function niceStep(raw) {
  const p = Math.pow(10, Math.floor(Math.log10(raw)));
  const m = raw / p;
  return (m < 1.5 ? 1 : m < 3.5 ? 2 : m < 7.5 ? 5 : 10) * p;
}
function tickText(v, step) {
  if (Math.abs(v) < step * 1e-6) return '0';
  const decimals = Math.max(0, -Math.floor(Math.log10(step) + 1e-9));
  return decimals > 4 ? v.toExponential(1) : v.toFixed(decimals);
}

function drawChartBackground(ch) {
  const W = 420, H = 230, dpr = window.devicePixelRatio || 1;
  ch.canvas.width = W * dpr; ch.canvas.height = H * dpr;
  ch.canvas.style.width = W + 'px'; ch.canvas.style.height = H + 'px';
  const g = ch.canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = '#fff'; g.fillRect(0, 0, W, H);
  const L = 58, R = 18, T = 24, B = 86;  // legend below the axes, outside the data
  let lo = Infinity, hi = -Infinity;
  for (const c of ch.curves) for (const v of c.v) { if (v < lo) lo = v; if (v > hi) hi = v; }
  // A limit far beyond the data (errors of 0.01 mm against a 1 mm tolerance) would flatten the
  // curves: such a limit is named at the top instead of drawn.
  const span = Math.max(Math.abs(lo), Math.abs(hi));
  const shown = ch.p.limits.filter(l => !isFinite(span) || Math.abs(l.value) <= 5 * span);
  const offScale = ch.p.limits.filter(l => !shown.includes(l));
  for (const l of shown) { lo = Math.min(lo, l.value); hi = Math.max(hi, l.value); }
  if (!isFinite(lo)) { lo = 0; hi = 1; }
  lo = Math.min(lo, 0);
  if (hi - lo < 1e-12) hi = lo + 1;
  hi += 0.05 * (hi - lo);
  const x = t => L + (t - t0) / (t1 - t0) * (W - L - R);
  const y = v => T + (hi - v) / (hi - lo) * (H - T - B);
  ch.x = x; ch.top = T; ch.bottom = H - B;
  g.fillStyle = '#222'; g.font = 'bold 13px sans-serif';
  g.fillText(ch.p.title, L, 15);
  g.strokeStyle = '#888'; g.lineWidth = 1;
  g.strokeRect(L, T, W - L - R, H - T - B);
  g.font = '11px sans-serif';
  const step = niceStep((hi - lo) / 4);
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
    const yy = y(v);
    g.fillStyle = '#444'; g.textAlign = 'right'; g.fillText(tickText(v, step), L - 4, yy + 4);
    g.strokeStyle = '#eee'; g.beginPath(); g.moveTo(L + 1, yy); g.lineTo(W - R - 1, yy); g.stroke();
  }
  const tStep = niceStep((t1 - t0) / 5);
  for (let t = Math.ceil(t0 / tStep) * tStep; t <= t1 + 1e-9 * tStep; t += tStep) {
    g.fillStyle = '#444'; g.textAlign = 'center'; g.fillText(tickText(t, tStep), x(t), H - B + 14);
  }
  g.textAlign = 'center'; g.fillText('time (s)', L + (W - L - R) / 2, H - B + 28);
  g.save(); g.translate(12, T + (H - T - B) / 2); g.rotate(-Math.PI / 2);
  g.fillText(ch.p.title.toLowerCase() + ' (' + ch.p.unit + ')', 0, 0); g.restore();
  g.textAlign = 'left';
  offScale.forEach((l, i) => {
    g.fillStyle = '#c00'; g.textAlign = 'right';
    g.fillText((l.value > hi ? '\u2191 ' : '\u2193 ') + l.label + ' (off scale)', W - R - 4, T + 14 + 14 * i);
    g.textAlign = 'left';
  });
  for (const l of shown) {
    g.strokeStyle = '#c00'; g.setLineDash([6, 4]); g.beginPath();
    g.moveTo(L, y(l.value)); g.lineTo(W - R, y(l.value)); g.stroke(); g.setLineDash([]);
    g.fillStyle = '#c00'; g.fillText(l.label, L + 4, y(l.value) - 4);
  }
  ch.curves.forEach((c, i) => {
    g.strokeStyle = CURVE_COLOURS[i % CURVE_COLOURS.length]; g.lineWidth = 1.5; g.beginPath();
    for (let k = 0; k < c.t.length; k++) (k ? g.lineTo : g.moveTo).call(g, x(c.t[k]), y(c.v[k]));
    g.stroke();
    const lx = L + (i % 2) * 180, ly = H - B + 44 + Math.floor(i / 2) * 15;
    g.fillStyle = CURVE_COLOURS[i % CURVE_COLOURS.length]; g.fillRect(lx, ly - 4, 16, 3);
    g.fillStyle = '#222'; g.fillText(c.label, lx + 20, ly);
  });
  ch.background = g.getImageData(0, 0, ch.canvas.width, ch.canvas.height);
}

function drawCursor(ch, t) {
  const g = ch.canvas.getContext('2d');
  g.putImageData(ch.background, 0, 0);
  g.strokeStyle = '#000'; g.lineWidth = 1; g.beginPath();
  g.moveTo(ch.x(t), ch.top); g.lineTo(ch.x(t), ch.bottom); g.stroke();
}

const slider = document.getElementById('slider');
const timeLabel = document.getElementById('time');
const playButton = document.getElementById('play');
const statusElement = document.getElementById('view-status');
slider.max = String(data.frame_count - 1);
let frame = 0;

// Screen positions (CSS px, page coordinates) of the points the headless test looks for.
function projectedPoints() {
  const rect = renderer.domElement.getBoundingClientRect();
  const out = [];
  for (const rb of robots) {
    for (const [name, i] of [['elbow', rb.r.elbow_point], ['wrist', rb.r.wrist_point], ['tool', rb.r.points_per_frame - 1]]) {
      const w = rb.point(frame, i);
      const s = w.clone().project(camera);
      out.push({ robot: rb.r.label, name, world: [w.x, w.y, w.z],
                 screen: [rect.left + (s.x + 1) / 2 * rect.width, rect.top + (1 - s.y) / 2 * rect.height] });
    }
  }
  return out;
}

function showFrame(f) {
  frame = Math.max(0, Math.min(data.frame_count - 1, f));
  for (const rb of robots) {
    for (let i = 0; i < rb.links.length; i++) placeOnSegment(rb.links[i], rb.point(frame, i), rb.point(frame, i + 1));
    const tp = rb.point(frame, rb.r.points_per_frame - 1);
    const o = frame * rb.stride + rb.r.points_per_frame * 3;
    rb.tool.position.copy(tp);
    rb.tool.quaternion.set(rb.frames[o], rb.frames[o + 1], rb.frames[o + 2], rb.frames[o + 3]);
  }
  if (beam) {
    // Faint where the MainController says the beam geometry does not hold (beam_defined = 0).
    beam.material.opacity = beamDefined.length && beamDefined[frame] < 0.5 ? 0.2 : 0.8;
    const s = robots[data.beam[0]], d = robots[data.beam[1]];
    const a = s.point(frame, s.r.points_per_frame - 1), b = d.point(frame, d.r.points_per_frame - 1);
    beam.scale.set(1, Math.max(a.distanceTo(b), 1e-6), 1);
    placeOnSegment(beam, a, b);
  }
  const t = frameTimes[frame];
  slider.value = String(frame);
  timeLabel.textContent = 't = ' + t.toFixed(3) + ' s';
  for (const ch of charts) drawCursor(ch, t);
  render();
  status.frame = frame;
  status.time_s = t;
}

function render() {
  renderer.render(scene, camera);
  const rect = renderer.domElement.getBoundingClientRect();
  status.viewport = [window.innerWidth, window.innerHeight];
  status.canvas = [rect.left, rect.top, rect.width, rect.height];
  status.points = projectedPoints();
  statusElement.textContent = JSON.stringify(status);
}

function resize() {
  const w = sceneDiv.clientWidth, h = sceneDiv.clientHeight;
  renderer.setSize(w, h);
  camera.aspect = w / Math.max(h, 1);
  camera.updateProjectionMatrix();
  render();
}

// Playback at `speed` simulated seconds per real second, from the current frame.
let speed = 1, playing = false, playStartReal = 0, playStartSim = 0, timer = null;
// One pending tick at most (a speed change restarts playback without a second timer chain).
function schedule(ms) {
  clearTimeout(timer);
  timer = setTimeout(tick, ms);
}
function setPlaying(on) {
  playing = on;
  status.playing = on;
  playButton.textContent = on ? 'pause' : 'play';
  if (on) {
    if (frame >= data.frame_count - 1) showFrame(0);
    playStartReal = performance.now();
    playStartSim = frameTimes[frame];
    schedule(0);
  }
}
// Timers rather than requestAnimationFrame: they also run in a headless browser's virtual time.
function tick() {
  if (!playing) return;
  const now = performance.now();
  const tSim = playStartSim + (now - playStartReal) / 1000 * speed;
  let f = frame;
  while (f + 1 < data.frame_count && frameTimes[f + 1] <= tSim) f++;
  showFrame(f);
  if (f >= data.frame_count - 1) {
    status.played_to_end = true;
    setPlaying(false);
    render();
    return;
  }
  schedule(1000 / 60);
}

function frameAt(t) {
  let best = 0;
  for (let f = 0; f < data.frame_count; f++) if (Math.abs(frameTimes[f] - t) < Math.abs(frameTimes[best] - t)) best = f;
  return best;
}

slider.addEventListener('input', () => { setPlaying(false); showFrame(Number(slider.value)); });
playButton.addEventListener('click', () => setPlaying(!playing));
document.getElementById('speed').addEventListener('change', e => { speed = Number(e.target.value); if (playing) setPlaying(true); });
controls.addEventListener('change', render);
for (const ch of charts) ch.canvas.addEventListener('click', e => {
  const rect = ch.canvas.getBoundingClientRect();
  const x = e.clientX - rect.left;
  const t = t0 + (x - 58) / (420 - 58 - 18) * (t1 - t0);
  setPlaying(false);
  showFrame(frameAt(t));
});
window.addEventListener('resize', resize);

const legend = document.getElementById('legend');
for (const rb of robots) {
  const div = document.createElement('div');
  div.innerHTML = '<span class="swatch"></span>';
  div.firstChild.style.background = rb.r.colour;
  div.append(rb.r.label + ' (' + rb.r.robot + (rb.role ? ', ' + rb.role : '') + '): arm and actual tool path');
  legend.appendChild(div);
}
legend.insertAdjacentHTML('beforeend', '<div><span class="swatch" style="background:#222"></span>intended tool path (dashed)</div>' +
  (beam ? '<div><span class="swatch" style="background:#f0c000"></span>beam (source to detector)</div>' : ''));
document.getElementById('title').textContent = data.title;
const notes = document.getElementById('notes');
for (const n of data.notes) notes.append(n, document.createElement('br'));

for (const ch of charts) drawChartBackground(ch);
const hash = new URLSearchParams(location.hash.slice(1));
const fixedSize = /^(\d+)x(\d+)$/.exec(hash.get('size') || '');
if (fixedSize) {
  sceneDiv.style.flex = 'none';
  sceneDiv.style.width = fixedSize[1] + 'px';
  sceneDiv.style.height = fixedSize[2] + 'px';
}
if (hash.has('speed')) speed = Number(hash.get('speed')) || 1;
document.getElementById('speed').value = String(speed);
resize();
showFrame(hash.has('t') ? frameAt(Number(hash.get('t'))) : 0);
status.ready = true;
render();
if (hash.has('play')) setPlaying(true);
