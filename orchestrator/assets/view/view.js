// The 3-D view of one run. Everything it shows was computed by the orchestrator
// (orchestrator/src/results/view): arm frames per frame, link meshes in their frames, paths,
// curves. Units: m, s, world frame (x along the table, y across, z up). URL hash (joined by &):
// t=<s> shows that time, play plays from the start, speed=<factor> sets the playback speed
// (simulated s per real s), size=<w>x<h> gives the 3-D canvas a fixed size in CSS px
// (screenshots of the same framing at any window size), camera=<preset> (default, table, beam,
// above, tools) chooses the camera, meshes=0|1, capsules=0|1, paths=0|1, frames=0|1 set the
// layers.
import * as THREE from 'three';
import { OrbitControls } from 'three/addons/controls/OrbitControls.js';

const data = JSON.parse(document.getElementById('view-data').textContent);
const status = { ready: false, errors: window.viewErrors, frame: 0, frame_count: data.frame_count,
                 time_s: 0, playing: false, played_to_end: false, points: [], probes: [], camera: 'default' };
const hash = new URLSearchParams(location.hash.slice(1));

function bytes(b64) {
  if (!b64) return new Uint8Array(0);
  const bin = atob(b64);
  const out = new Uint8Array(bin.length);
  for (let i = 0; i < bin.length; i++) out[i] = bin.charCodeAt(i);
  return out;
}
const floats = b64 => new Float32Array(bytes(b64).buffer);

// Layers the toggles switch (the hash may set them).
const layers = { meshes: true, capsules: false, paths: true, frames: false };
for (const k of Object.keys(layers)) if (hash.has(k)) layers[k] = hash.get(k) !== '0';

const ROBOT_NAMES = { panda: 'Panda', kinova_gen3: 'Kinova Gen3', ur10: 'UR10' };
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
// Solid objects that hide what is behind them (for the probes: which arm a pixel shows).
const occluders = [];

const Y_AXIS = new THREE.Vector3(0, 1, 0);
// Places a Y-aligned mesh (capsule, cylinder) on the segment a-b.
function placeOnSegment(mesh, a, b) {
  const d = new THREE.Vector3().subVectors(b, a);
  const len = d.length();
  mesh.position.copy(a).addScaledVector(d, 0.5);
  if (len > 1e-9) mesh.quaternion.setFromUnitVectors(Y_AXIS, d.divideScalar(len));
}

// The scenario's environment: floor, boxes (table), capsules (patient, translucent so the beam
// and the isocentre show through), isocentre.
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
    occluders.push(m);
  }
  for (const c of env.capsules) {
    const a = new THREE.Vector3(...c.a_world_m), b = new THREE.Vector3(...c.b_world_m);
    const m = new THREE.Mesh(new THREE.CapsuleGeometry(c.radius_m, a.distanceTo(b), 8, 24),
      new THREE.MeshStandardMaterial({ color: 0xe9c9a8, roughness: 0.9, transparent: true, opacity: 0.3, depthWrite: false }));
    placeOnSegment(m, a, b);
    m.renderOrder = 2;
    scene.add(m);
  }
  if (env.isocentre_world_m) {
    const iso = new THREE.Mesh(new THREE.SphereGeometry(0.012, 16, 12),
      new THREE.MeshBasicMaterial({ color: 0xd01010 }));
    iso.position.set(...env.isocentre_world_m);
    scene.add(iso);
  }
}

const pathLines = [];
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
  pathLines.push(line);
}

// A link mesh as non-indexed triangles with creased normals: smooth across edges of less than
// 35 degrees, sharp across the rest (the CAD models' edges), so decimated housings neither look
// faceted nor smeared.
const CREASE_COS = Math.cos(35 * Math.PI / 180);
function meshGeometry(m) {
  const p = floats(m.positions);
  const raw = bytes(m.indices);
  const idx = m.index_bytes === 2 ? new Uint16Array(raw.buffer) : new Uint32Array(raw.buffer);
  const nf = idx.length / 3, nv = p.length / 3;
  const fn = new Float32Array(3 * nf);
  const a = new THREE.Vector3(), b = new THREE.Vector3(), c = new THREE.Vector3();
  for (let f = 0; f < nf; f++) {
    a.fromArray(p, 3 * idx[3 * f]); b.fromArray(p, 3 * idx[3 * f + 1]); c.fromArray(p, 3 * idx[3 * f + 2]);
    b.sub(a); c.sub(a); b.cross(c);  // length: twice the area (area-weighted normals)
    fn.set([b.x, b.y, b.z], 3 * f);
  }
  // Faces around each vertex (compressed rows).
  const start = new Uint32Array(nv + 1);
  for (const v of idx) start[v + 1]++;
  for (let v = 0; v < nv; v++) start[v + 1] += start[v];
  const fill = start.slice(0, nv), around = new Uint32Array(idx.length);
  for (let k = 0; k < idx.length; k++) around[fill[idx[k]]++] = Math.floor(k / 3);
  const pos = new Float32Array(9 * nf), nor = new Float32Array(9 * nf);
  const nf0 = new THREE.Vector3(), ng = new THREE.Vector3(), sum = new THREE.Vector3();
  for (let f = 0; f < nf; f++) {
    nf0.fromArray(fn, 3 * f).normalize();
    for (let k = 0; k < 3; k++) {
      const v = idx[3 * f + k];
      sum.set(0, 0, 0);
      for (let s = start[v]; s < start[v + 1]; s++) {
        ng.fromArray(fn, 3 * around[s]);
        const len = ng.length();
        if (len > 0 && ng.dot(nf0) >= CREASE_COS * len) sum.add(ng);
      }
      if (sum.lengthSq() === 0) sum.copy(nf0);
      sum.normalize();
      pos.set([p[3 * v], p[3 * v + 1], p[3 * v + 2]], 9 * f + 3 * k);
      nor.set([sum.x, sum.y, sum.z], 9 * f + 3 * k);
    }
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setAttribute('normal', new THREE.BufferAttribute(nor, 3));
  g.computeBoundingSphere();
  return g;
}
const geometries = {};
for (const [name, list] of Object.entries(data.meshes || {})) geometries[name] = list.map(meshGeometry);

// The arms: link meshes in their frames (base, joints), or capsules for a robot without meshes;
// the Safety's volumes as capsules (a toggle); the bracket from the flange to the tool; the tool.
const robots = data.robots.map((r, index) => {
  const frames = floats(r.frames);
  const rotations = floats(r.frame_rotations);
  const stride = r.points_per_frame * 3 + 4;
  const dof = r.points_per_frame - 3;
  const colour = new THREE.Color(r.colour);
  const point = (f, i) => new THREE.Vector3(frames[f * stride + 3 * i], frames[f * stride + 3 * i + 1], frames[f * stride + 3 * i + 2]);
  // The base frame and each joint frame, moved every frame; meshes and axes ride on them.
  const groups = [];
  for (let k = 0; k <= dof; k++) { const g = new THREE.Group(); scene.add(g); groups.push(g); }
  const meshes = [];
  const hasMeshes = !!r.mesh_set;
  if (hasMeshes) {
    const material = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.5, metalness: 0.05 });
    data.meshes[r.mesh_set].forEach((m, i) => {
      const mesh = new THREE.Mesh(geometries[r.mesh_set][i], material);
      mesh.userData.robot = index;
      groups[m.frame].add(mesh);
      meshes.push(mesh);
      occluders.push(mesh);
    });
  }
  // The Safety's volumes: a capsule per link (base, joints, flange), the tool capsule (flange to
  // tool frame origin), the device sphere (at the tool frame origin).
  const cap = r.capsules;
  const capsuleMaterial = new THREE.MeshStandardMaterial({ color: colour, roughness: 0.55 });
  const capsules = [];
  for (let i = 0; i <= dof; i++) {
    const len = point(0, i).distanceTo(point(0, i + 1));
    const m = new THREE.Mesh(new THREE.CapsuleGeometry(cap.link_radii_m[i], len, 6, 20), capsuleMaterial);
    m.userData = { robot: index, from: i, to: i + 1 };
    capsules.push(m);
  }
  if (cap.tool_radius_m) {
    const len = point(0, dof + 1).distanceTo(point(0, dof + 2));
    const m = new THREE.Mesh(new THREE.CapsuleGeometry(cap.tool_radius_m, len, 6, 20), capsuleMaterial);
    m.userData = { robot: index, from: dof + 1, to: dof + 2 };
    capsules.push(m);
  }
  if (cap.device_radius_m) {
    const m = new THREE.Mesh(new THREE.SphereGeometry(cap.device_radius_m, 24, 16), capsuleMaterial);
    m.userData = { robot: index, from: dof + 2, to: dof + 2 };
    capsules.push(m);
  }
  for (const m of capsules) { m.renderOrder = 1; scene.add(m); occluders.push(m); }
  // The bracket holding the tool (flange to tool frame origin), drawn with the meshes.
  const bracket = new THREE.Mesh(new THREE.CylinderGeometry(0.018, 0.018, 1, 16),
    new THREE.MeshStandardMaterial({ color: 0x555555, roughness: 0.5 }));
  scene.add(bracket);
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
  occluders.push(...tool.children, bracket);
  // Coordinate frames (x red, y green, z blue) of the base, the joints and the tool.
  const axes = [];
  for (const g of groups) { const a = new THREE.AxesHelper(0.1); g.add(a); axes.push(a); }
  const toolAxes = new THREE.AxesHelper(0.12);
  tool.add(toolAxes);
  axes.push(toolAxes);
  // A pedestal from the floor to a raised base (the scene gives none; the base must stand on something).
  const base = point(0, 0);
  if (base.z - floorZ > 0.05) {
    const pedestal = new THREE.Mesh(new THREE.CylinderGeometry(0.1, 0.12, base.z - floorZ, 24),
      new THREE.MeshStandardMaterial({ color: 0x6b6f75, roughness: 0.7 }));
    placeOnSegment(pedestal, new THREE.Vector3(base.x, base.y, floorZ), base);
    scene.add(pedestal);
    occluders.push(pedestal);
  }
  pathLine(r.actual_path_world_m, r.colour, false);
  if (r.intended_path_world_m) pathLine(r.intended_path_world_m, 0x222222, true);
  return { r, index, frames, rotations, stride, dof, point, groups, meshes, hasMeshes, capsules,
           capsuleMaterial, bracket, tool, axes, role };
});

let beam = null;
const beamDefined = floats(data.beam_defined);
if (data.beam) {
  beam = new THREE.Mesh(new THREE.CylinderGeometry(0.004, 0.004, 1, 12),
    new THREE.MeshBasicMaterial({ color: 0xf0c000, transparent: true, opacity: 0.8 }));
  beam.renderOrder = 3;
  scene.add(beam);
}

// Which layers show: meshes and the bracket; the Safety's capsules (translucent over the meshes,
// opaque where they are the arm: a robot without meshes, or with the meshes hidden); paths; axes.
function applyLayers() {
  for (const rb of robots) {
    for (const m of rb.meshes) m.visible = layers.meshes;
    rb.bracket.visible = layers.meshes || !rb.hasMeshes;
    const capsulesAreTheArm = !rb.hasMeshes || !layers.meshes;
    const show = layers.capsules || (!rb.hasMeshes && layers.meshes);
    for (const m of rb.capsules) m.visible = show;
    const translucent = !capsulesAreTheArm;
    rb.capsuleMaterial.transparent = translucent;
    rb.capsuleMaterial.opacity = translucent ? 0.4 : 1;
    rb.capsuleMaterial.depthWrite = !translucent;
    rb.capsuleMaterial.needsUpdate = true;
    for (const a of rb.axes) a.visible = layers.frames;
  }
  for (const l of pathLines) l.visible = layers.paths;
  status.layers = { ...layers };
  for (const [k, box] of Object.entries(layerBoxes)) box.checked = layers[k];
  updateLegend();
}

// Camera: the presets look at the isocentre (else the bases' centre) from far enough for every
// arm point; 'tools' frames the two tools close up at the frame shown, 'beam' looks along the beam.
const target0 = new THREE.Vector3();
if (env && env.isocentre_world_m) target0.set(...env.isocentre_world_m).add(new THREE.Vector3(0, 0, -0.2));
else if (robots.length) {
  for (const rb of robots) target0.add(rb.point(0, 0));
  target0.divideScalar(robots.length);
  target0.z += 0.4;
}
// Every frame's arm points (a stride over long runs), plus 0.15 m for the housings around them.
let reach = 0.6;
for (const rb of robots)
  for (let f = 0; f < data.frame_count; f += Math.max(1, Math.floor(data.frame_count / 400)))
    for (let i = 0; i < rb.r.points_per_frame; i++) reach = Math.max(reach, rb.point(f, i).distanceTo(target0) + 0.15);
// Far enough that a sphere of radius `reach` around the target fits the vertical field of view.
const fitDistance = reach / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2));
const controls = new OrbitControls(camera, renderer.domElement);
let frame = 0;

function toolPoint(rb, f) { return rb.point(f, rb.r.points_per_frame - 1); }
const PRESETS = {
  default: { label: 'overview', place: () => [target0, new THREE.Vector3(1.0, -0.45, 0.75).normalize().multiplyScalar(fitDistance)] },
  table: { label: 'along the table', place: () => [target0, new THREE.Vector3(1, 0, 0.28).normalize().multiplyScalar(fitDistance)] },
  above: { label: 'from above', place: () => [target0, new THREE.Vector3(0, -1e-3, 1).multiplyScalar(fitDistance)] },
  tools: { label: 'tools', place: () => {
    const t = new THREE.Vector3();
    for (const rb of robots) t.add(toolPoint(rb, frame));
    t.divideScalar(Math.max(robots.length, 1));
    let span = 0.3;
    for (const rb of robots) span = Math.max(span, toolPoint(rb, frame).distanceTo(t) + 0.15);
    return [t, new THREE.Vector3(1.0, -0.25, 0.45).normalize().multiplyScalar(span / Math.sin(THREE.MathUtils.degToRad(camera.fov / 2)))];
  } },
};
// The beam's eye view: from behind the source on the beam's axis, looking at the detector, with
// everything nearer than just past the source clipped away (its arm and housing would hide the
// beam): the beam, the isocentre on it and the detector centred on it.
if (data.beam) PRESETS.beam = { label: "beam's eye view", place: () => {
  const s = toolPoint(robots[data.beam[0]], frame), d = toolPoint(robots[data.beam[1]], frame);
  const back = s.clone().sub(d).normalize().multiplyScalar(0.8);
  return [d, s.clone().add(back).sub(d), back.length() + 0.02];
} };
const NEAR_M = 0.05;
function setCamera(name) {
  if (!PRESETS[name]) name = 'default';
  const [t, offset, near] = PRESETS[name].place();
  controls.target.copy(t);
  camera.position.copy(t).add(offset);
  camera.up.set(0, 0, 1);
  camera.near = near || NEAR_M;
  camera.updateProjectionMatrix();
  controls.update();
  status.camera = name;
  for (const [k, b] of Object.entries(presetButtons)) b.classList.toggle('on', k === name);
  render();
}

// Charts beside the scene, one canvas per panel, the current time as a cursor.
const side = document.getElementById('side');
const charts = data.panels.map(p => {
  const canvas = document.createElement('canvas');
  side.appendChild(canvas);
  const curves = p.curves.map(c => ({ ...c, t: floats(c.t), v: floats(c.v) }));
  return { p, canvas, curves, background: null };
});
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

const CHART = { W: 400, L: 58, R: 16, T: 24, plotH: 120 };
// Legend entries flowing in rows under the axes, each as wide as its text: never clipped, never
// overlapping; a curve drawn on top of an earlier one (the same values) says so.
function legendLayout(g, ch) {
  const { W, L, R } = CHART;
  const entries = ch.curves.map((c, i) => {
    let label = c.label;
    for (let j = 0; j < i; j++) if (sameCurve(ch.curves[j], c, ch.span)) { label += ' (on ' + ch.curves[j].label + ')'; break; }
    return { c, label };
  });
  let x = L, row = 0;
  for (const e of entries) {
    const w = 22 + g.measureText(e.label).width + 14;
    if (x > L && x + w > W - R) { x = L; row++; }
    e.x = x; e.row = row;
    x += w;
  }
  return { entries, rows: entries.length ? row + 1 : 0 };
}
function sameCurve(a, b, span) {
  if (a.t.length !== b.t.length) return false;
  for (let k = 0; k < a.t.length; k++)
    if (a.t[k] !== b.t[k] || !(Math.abs(a.v[k] - b.v[k]) <= 2e-3 * span)) return false;
  return true;
}

function drawChartBackground(ch) {
  const { W, L, R, T, plotH } = CHART;
  const dpr = window.devicePixelRatio || 1;
  const g0 = ch.canvas.getContext('2d');
  g0.font = '11px sans-serif';
  let lo = Infinity, hi = -Infinity;
  for (const c of ch.curves) for (const v of c.v) { if (v < lo) lo = v; if (v > hi) hi = v; }
  ch.span = isFinite(hi - lo) ? Math.max(hi - lo, Math.abs(hi), 1e-12) : 1;
  const legend = legendLayout(g0, ch);
  const B = 40 + 15 * legend.rows + 6;
  const H = T + plotH + B;
  ch.canvas.width = W * dpr; ch.canvas.height = H * dpr;
  ch.canvas.style.width = W + 'px'; ch.canvas.style.height = H + 'px';
  const g = ch.canvas.getContext('2d');
  g.setTransform(dpr, 0, 0, dpr, 0, 0);
  g.fillStyle = '#fff'; g.fillRect(0, 0, W, H);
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
  const y = v => T + (hi - v) / (hi - lo) * plotH;
  ch.x = x; ch.top = T; ch.bottom = T + plotH;
  g.fillStyle = '#222'; g.font = 'bold 13px sans-serif';
  g.fillText(ch.p.title, L, 15);
  g.strokeStyle = '#888'; g.lineWidth = 1;
  g.strokeRect(L, T, W - L - R, plotH);
  g.font = '11px sans-serif';
  const step = niceStep((hi - lo) / 4);
  for (let v = Math.ceil(lo / step) * step; v <= hi + 1e-9 * step; v += step) {
    const yy = y(v);
    g.fillStyle = '#444'; g.textAlign = 'right'; g.fillText(tickText(v, step), L - 4, yy + 4);
    g.strokeStyle = '#eee'; g.beginPath(); g.moveTo(L + 1, yy); g.lineTo(W - R - 1, yy); g.stroke();
  }
  const tStep = niceStep((t1 - t0) / 5);
  for (let t = Math.ceil(t0 / tStep) * tStep; t <= t1 + 1e-9 * tStep; t += tStep) {
    g.fillStyle = '#444'; g.textAlign = 'center'; g.fillText(tickText(t, tStep), x(t), T + plotH + 14);
  }
  g.textAlign = 'center'; g.fillText('time (s)', L + (W - L - R) / 2, T + plotH + 28);
  g.save(); g.translate(12, T + plotH / 2); g.rotate(-Math.PI / 2);
  g.fillText(ch.p.unit, 0, 0); g.restore();
  offScale.forEach((l, i) => {
    g.fillStyle = '#555'; g.textAlign = 'right';
    g.fillText((l.value > hi ? '\u2191 ' : '\u2193 ') + l.label + ' (off scale)', W - R - 4, T + 14 + 14 * i);
  });
  g.textAlign = 'left';
  for (const l of shown) {
    g.strokeStyle = '#555'; g.setLineDash([6, 4]); g.beginPath();
    g.moveTo(L, y(l.value)); g.lineTo(W - R, y(l.value)); g.stroke(); g.setLineDash([]);
    g.fillStyle = '#555'; g.fillText(l.label, L + 4, y(l.value) - 4);
  }
  g.save();
  g.beginPath(); g.rect(L, T, W - L - R, plotH); g.clip();
  for (const c of ch.curves) {
    g.strokeStyle = c.colour; g.lineWidth = 1.5; g.setLineDash(c.dashed ? [5, 3] : []); g.beginPath();
    let pen = false;
    for (let k = 0; k < c.t.length; k++) {
      if (!isFinite(c.v[k])) { pen = false; continue; }
      (pen ? g.lineTo : g.moveTo).call(g, x(c.t[k]), y(c.v[k]));
      pen = true;
    }
    g.stroke();
  }
  g.restore();
  g.setLineDash([]);
  for (const e of legend.entries) {
    const ly = T + plotH + 46 + 15 * e.row;
    g.strokeStyle = e.c.colour; g.lineWidth = 2; g.setLineDash(e.c.dashed ? [5, 3] : []);
    g.beginPath(); g.moveTo(e.x, ly - 4); g.lineTo(e.x + 18, ly - 4); g.stroke(); g.setLineDash([]);
    g.fillStyle = '#222'; g.fillText(e.label, e.x + 22, ly);
  }
  ch.legend = legend;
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

// Screen positions (CSS px, page coordinates) of the points the headless test looks for.
function screenOf(w, rect) {
  const s = w.clone().project(camera);
  return [rect.left + (s.x + 1) / 2 * rect.width, rect.top + (1 - s.y) / 2 * rect.height];
}
function projectedPoints(rect) {
  const out = [];
  for (const rb of robots) {
    for (const [name, i] of [['elbow', rb.r.elbow_point], ['wrist', rb.r.wrist_point], ['tool', rb.r.points_per_frame - 1]]) {
      const w = rb.point(frame, i);
      out.push({ robot: rb.r.label, name, world: [w.x, w.y, w.z], screen: screenOf(w, rect) });
    }
  }
  return out;
}
// Per robot, each joint frame origin (on the joint's axis, inside its housing): where it is on
// the screen, and what the first solid surface on the line of sight to it belongs to ('mesh' or
// 'capsule' of this robot, or 'other'), so a test can tell which pixels must show the arm.
const raycaster = new THREE.Raycaster();
function probes(rect) {
  const out = [];
  scene.updateMatrixWorld();
  const visible = occluders.filter(o => { for (let p = o; p; p = p.parent) if (!p.visible) return false; return true; });
  for (const rb of robots) {
    for (let j = 1; j <= rb.dof; j++) {
      const w = rb.point(frame, j);
      const dir = w.clone().sub(camera.position);
      const dist = dir.length();
      raycaster.set(camera.position, dir.normalize());
      raycaster.near = camera.near;
      raycaster.far = dist + 0.3;
      const hit = raycaster.intersectObjects(visible, false)[0];
      let first = 'none';
      if (hit) {
        const o = hit.object;
        first = o.userData.robot === rb.index ? (rb.meshes.includes(o) ? 'mesh' : rb.capsules.includes(o) ? 'capsule' : 'other') : 'other';
      }
      out.push({ robot: rb.r.label, joint: j, world: [w.x, w.y, w.z], screen: screenOf(w, rect),
                 first, depth_m: hit ? hit.distance : null, distance_m: dist });
    }
  }
  return out;
}

// The canvas's own pixels (what WebGL drew, the drawing buffer is preserved), CSS px from its top
// left: RGB bytes row by row from the top.
function canvasPixels() {
  const gl = renderer.getContext();
  const w = gl.drawingBufferWidth, h = gl.drawingBufferHeight;
  const rgba = new Uint8Array(w * h * 4);
  gl.readPixels(0, 0, w, h, gl.RGBA, gl.UNSIGNED_BYTE, rgba);
  const dpr = renderer.getPixelRatio();
  return { w, h, dpr, at: (x, y) => {
    const px = Math.min(w - 1, Math.max(0, Math.round(x * dpr))), py = Math.min(h - 1, Math.max(0, Math.round(y * dpr)));
    const o = ((h - 1 - py) * w + px) * 4;
    return [rgba[o], rgba[o + 1], rgba[o + 2]];
  } };
}
// hash 'selftest': every camera preset in turn at the frame shown, recording the probes with the
// 7x7 CSS px of the canvas around each and the canvas on an 8 px grid (RGB, base64), for the
// headless test in one browser run; then back to `camera`.
function selfTest(camera) {
  const rect = renderer.domElement.getBoundingClientRect();
  status.selftest = {};
  for (const name of Object.keys(PRESETS)) {
    setCamera(name);
    const px = canvasPixels();
    const list = probes(rect).map(p => {
      const x = p.screen[0] - rect.left, y = p.screen[1] - rect.top;
      const patch = [];
      for (let dy = -3; dy <= 3; dy++) for (let dx = -3; dx <= 3; dx++) patch.push(px.at(x + dx, y + dy));
      return { ...p, patch };
    });
    const step = 8, gw = Math.floor(rect.width / step), gh = Math.floor(rect.height / step);
    let bin = '';
    for (let gy = 0; gy < gh; gy++) for (let gx = 0; gx < gw; gx++) {
      const c = px.at(gx * step + step / 2, gy * step + step / 2);
      bin += String.fromCharCode(c[0], c[1], c[2]);
    }
    status.selftest[name] = { probes: list, grid: { step, w: gw, h: gh, rgb: btoa(bin) } };
  }
  setCamera(camera);
}

function showFrame(f) {
  frame = Math.max(0, Math.min(data.frame_count - 1, f));
  for (const rb of robots) {
    const rot = new THREE.Quaternion();
    for (let k = 0; k <= rb.dof; k++) {
      const o = (frame * (rb.dof + 1) + k) * 4;
      rb.groups[k].position.copy(rb.point(frame, k));
      rb.groups[k].quaternion.set(rb.rotations[o], rb.rotations[o + 1], rb.rotations[o + 2], rb.rotations[o + 3]);
    }
    for (const m of rb.capsules) {
      const a = rb.point(frame, m.userData.from), b = rb.point(frame, m.userData.to);
      if (m.userData.from === m.userData.to) m.position.copy(a); else placeOnSegment(m, a, b);
    }
    const flange = rb.point(frame, rb.dof + 1), tp = rb.point(frame, rb.dof + 2);
    rb.bracket.scale.set(1, Math.max(flange.distanceTo(tp), 1e-6), 1);
    placeOnSegment(rb.bracket, flange, tp);
    const o = frame * rb.stride + rb.r.points_per_frame * 3;
    rb.tool.position.copy(tp);
    rot.set(rb.frames[o], rb.frames[o + 1], rb.frames[o + 2], rb.frames[o + 3]);
    rb.tool.quaternion.copy(rot);
  }
  if (beam) {
    // Faint where the MainController says the beam geometry does not hold (beam_defined = 0).
    beam.material.opacity = beamDefined.length && beamDefined[frame] < 0.5 ? 0.2 : 0.8;
    const s = robots[data.beam[0]], d = robots[data.beam[1]];
    const a = toolPoint(s, frame), b = toolPoint(d, frame);
    beam.scale.set(1, Math.max(a.distanceTo(b), 1e-6), 1);
    placeOnSegment(beam, a, b);
  }
  const t = frameTimes[frame];
  slider.value = String(frame);
  timeLabel.textContent = 't = ' + t.toFixed(3) + ' s';
  for (const ch of charts) drawCursor(ch, t);
  status.frame = frame;
  status.time_s = t;
  render();
}

function render() {
  renderer.render(scene, camera);
  const rect = renderer.domElement.getBoundingClientRect();
  status.viewport = [window.innerWidth, window.innerHeight];
  status.canvas = [rect.left, rect.top, rect.width, rect.height];
  status.points = projectedPoints(rect);
  if (status.ready) status.probes = probes(rect);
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
// Turning the camera by hand leaves the beam's eye view: nothing stays clipped.
controls.addEventListener('start', () => {
  if (camera.near !== NEAR_M) { camera.near = NEAR_M; camera.updateProjectionMatrix(); }
});
for (const ch of charts) ch.canvas.addEventListener('click', e => {
  const rect = ch.canvas.getBoundingClientRect();
  const x = e.clientX - rect.left;
  const t = t0 + (x - CHART.L) / (CHART.W - CHART.L - CHART.R) * (t1 - t0);
  setPlaying(false);
  showFrame(frameAt(t));
});
window.addEventListener('resize', resize);

// Controls over the scene: camera presets and layer toggles (built with DOM calls: no data
// string ever becomes markup).
const controlsDiv = document.getElementById('controls');
function element(tag, text, cls) {
  const e = document.createElement(tag);
  if (text != null) e.textContent = text;
  if (cls) e.className = cls;
  return e;
}
const presetButtons = {};
const cameraRow = element('div');
cameraRow.append(element('span', 'camera '));
for (const [name, p] of Object.entries(PRESETS)) {
  const b = element('button', p.label);
  b.dataset.preset = name;
  b.addEventListener('click', () => setCamera(name));
  cameraRow.append(b);
  presetButtons[name] = b;
}
controlsDiv.append(cameraRow);
const layerBoxes = {};
const layerRow = element('div');
const anyMeshes = robots.some(rb => rb.hasMeshes);
for (const [k, text] of [['meshes', 'robot meshes'], ['capsules', 'Safety capsules'], ['paths', 'paths'], ['frames', 'frames']]) {
  if (k === 'meshes' && !anyMeshes) continue;
  const label = element('label');
  const box = document.createElement('input');
  box.type = 'checkbox';
  box.dataset.layer = k;
  box.addEventListener('change', () => { layers[k] = box.checked; applyLayers(); render(); });
  label.append(box, ' ' + text);
  layerRow.append(label);
  layerBoxes[k] = box;
}
controlsDiv.append(layerRow);

// The legend: what each colour is, only for what is shown.
const legend = document.getElementById('legend');
function legendRow(colour, text, style) {
  const div = element('div');
  const swatch = element('span', null, 'swatch');
  swatch.style.background = colour;
  if (style) Object.assign(swatch.style, style);
  div.append(swatch, text);
  legend.append(div);
}
function updateLegend() {
  legend.replaceChildren();
  for (const rb of robots) {
    const name = ROBOT_NAMES[rb.r.robot] || rb.r.robot;
    legendRow(rb.r.colour, rb.r.label + ' (' + name + (rb.role ? ', ' + rb.role : '') + ')' +
      (layers.paths ? ': arm, actual tool path' : ': arm'));
  }
  if (layers.paths) legendRow('#222', 'intended tool path (dashed)');
  if (beam) legendRow('#f0c000', 'beam, source to detector (faint: not aimed)');
  if (env && env.capsules.length) legendRow('#e9c9a8', 'patient (translucent)');
  if (env && env.isocentre_world_m) legendRow('#d01010', 'isocentre', { height: '8px', width: '8px', borderRadius: '4px' });
  const capsuleRobots = robots.filter(rb => layers.capsules || !rb.hasMeshes);
  for (const rb of capsuleRobots)
    legendRow(rb.r.colour, rb.r.label + ' capsules: ' + rb.r.capsules.source, { opacity: rb.hasMeshes && layers.meshes ? 0.45 : 1, height: '8px' });
  if (layers.frames) legendRow('linear-gradient(90deg, #f00 33%, #0c0 33% 66%, #00f 66%)', 'frames: x, y, z');
}

document.getElementById('title').textContent = data.title;
const notes = document.getElementById('notes');
for (const n of data.notes) notes.append(n, document.createElement('br'));

for (const ch of charts) drawChartBackground(ch);
const fixedSize = /^(\d+)x(\d+)$/.exec(hash.get('size') || '');
if (fixedSize) {
  sceneDiv.style.flex = 'none';
  sceneDiv.style.width = fixedSize[1] + 'px';
  sceneDiv.style.height = fixedSize[2] + 'px';
}
if (hash.has('speed')) speed = Number(hash.get('speed')) || 1;
document.getElementById('speed').value = String(speed);
applyLayers();
resize();
frame = hash.has('t') ? frameAt(Number(hash.get('t'))) : 0;
setCamera(hash.get('camera') || 'default');
showFrame(frame);
status.presets = Object.keys(PRESETS);
status.ready = true;
if (hash.has('selftest')) selfTest(hash.get('camera') || 'default');
render();
if (hash.has('play')) setPlaying(true);
