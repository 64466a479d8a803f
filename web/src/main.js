// The opendexgrasp viewer: talks to the service that served this page (same origin).
// Page state for tests and scripts: window.__odg (see docs/SERVE.md).
import * as THREE from "three";
import { OrbitControls } from "three/addons/controls/OrbitControls.js";

const state = {
  ready: false, // objects listed, hand mesh loaded
  mode: "generate", // or "dataset"
  objects: 0,
  grasps: 0, // grasps in the last answer
  current: -1, // grasp shown
  drawn: false, // the current grasp's hand meshes and the object are in the scene and rendered
  handLinksDrawn: 0,
  points: 0,
  error: null,
};
window.__odg = state;

const $ = (id) => document.getElementById(id);
const status = (text) => { $("status").textContent = text; };

// --- scene -------------------------------------------------------------------------------
const view = $("view");
const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
renderer.setPixelRatio(window.devicePixelRatio || 1);
view.appendChild(renderer.domElement);
const scene = new THREE.Scene();
scene.background = new THREE.Color(0x1e2227);
const camera = new THREE.PerspectiveCamera(40, 1, 0.005, 20);
camera.up.set(0, 0, 1); // object frames are z-up
camera.position.set(0.45, -0.45, 0.35);
const controls = new OrbitControls(camera, renderer.domElement);
controls.addEventListener("change", render);
scene.add(new THREE.HemisphereLight(0xffffff, 0x444444, 1.6));
const sun = new THREE.DirectionalLight(0xffffff, 1.6);
sun.position.set(1, -1, 2);
scene.add(sun);
const grid = new THREE.GridHelper(0.6, 12, 0x555555, 0x333333);
grid.rotation.x = Math.PI / 2;
scene.add(grid);
const objectGroup = new THREE.Group();
const handGroup = new THREE.Group();
scene.add(objectGroup, handGroup);

function resize() {
  const w = view.clientWidth || 640, h = view.clientHeight || 480;
  renderer.setSize(w, h, false);
  camera.aspect = w / h;
  camera.updateProjectionMatrix();
  render();
}
function render() { renderer.render(scene, camera); }
window.addEventListener("resize", resize);

// `dispose`: free the children's GPU buffers (not for the hand: its link geometries and
// material are shared by every grasp).
function clear(group, dispose = true) {
  for (const c of [...group.children]) {
    group.remove(c);
    if (dispose) c.traverse?.((o) => { o.geometry?.dispose(); o.material?.dispose?.(); });
  }
}

// Blue (0) -> cyan -> green -> yellow -> red (1).
function heat(t) {
  const x = Math.min(1, Math.max(0, t));
  const stops = [[0, 0, 1], [0, 1, 1], [0, 1, 0], [1, 1, 0], [1, 0, 0]];
  const f = x * (stops.length - 1), i = Math.min(stops.length - 2, Math.floor(f)), u = f - i;
  return stops[i].map((a, k) => a + (stops[i + 1][k] - a) * u);
}

function meshGeometry(m) {
  const g = new THREE.BufferGeometry();
  g.setAttribute("position", new THREE.Float32BufferAttribute(m.vertices, 3));
  g.setIndex(m.faces);
  if (m.face_colours && m.face_colours.length === m.faces.length) {
    // Per-face colours need unshared vertices.
    const flat = g.toNonIndexed();
    const colours = new Float32Array(m.faces.length * 3);
    for (let f = 0; f < m.faces.length / 3; f++) {
      for (let v = 0; v < 3; v++) {
        for (let k = 0; k < 3; k++) colours[(f * 3 + v) * 3 + k] = m.face_colours[f * 3 + k] / 255;
      }
    }
    flat.setAttribute("color", new THREE.Float32BufferAttribute(colours, 3));
    flat.computeVertexNormals();
    return flat;
  }
  g.computeVertexNormals();
  return g;
}

function drawObject(mesh, points, affordance) {
  clear(objectGroup);
  if (mesh) {
    const mat = new THREE.MeshStandardMaterial({ vertexColors: !!mesh.face_colours?.length, color: mesh.face_colours?.length ? 0xffffff : 0x999999, transparent: true, opacity: 0.55, roughness: 0.8 });
    objectGroup.add(new THREE.Mesh(meshGeometry(mesh), mat));
  }
  if (points && points.length) {
    const pos = new Float32Array(points.length * 3), col = new Float32Array(points.length * 3);
    points.forEach((p, i) => {
      pos.set(p, i * 3);
      col.set(affordance ? heat(affordance[i]) : [0.8, 0.8, 0.8], i * 3);
    });
    const g = new THREE.BufferGeometry();
    g.setAttribute("position", new THREE.BufferAttribute(pos, 3));
    g.setAttribute("color", new THREE.BufferAttribute(col, 3));
    objectGroup.add(new THREE.Points(g, new THREE.PointsMaterial({ size: 4, sizeAttenuation: false, vertexColors: true })));
    state.points = points.length;
  }
  frameObject();
}

function frameObject() {
  const box = new THREE.Box3().setFromObject(objectGroup);
  if (box.isEmpty()) return;
  const c = box.getCenter(new THREE.Vector3());
  const r = Math.max(0.05, box.getSize(new THREE.Vector3()).length());
  controls.target.copy(c);
  camera.position.copy(c).add(new THREE.Vector3(1.1, -1.1, 0.8).multiplyScalar(r));
  controls.update();
}

// --- hand --------------------------------------------------------------------------------
let handLinks = null; // [{name, geometry}]
const handMaterial = new THREE.MeshStandardMaterial({ color: 0xd8b08c, roughness: 0.6, metalness: 0.05 });

async function loadHand() {
  const r = await api("/v1/hand/mesh");
  handLinks = r.links.map((l) => ({ name: l.name, geometry: meshGeometry(l) }));
}

function drawHand(linkNames, poses) {
  clear(handGroup, false);
  let drawn = 0;
  linkNames.forEach((name, i) => {
    const link = handLinks.find((l) => l.name === name);
    if (!link) return;
    const m = new THREE.Mesh(link.geometry, handMaterial);
    const p = poses[i];
    m.position.set(...p.translation_m);
    const [w, x, y, z] = p.rotation_wxyz;
    m.quaternion.set(x, y, z, w);
    handGroup.add(m);
    drawn++;
  });
  state.handLinksDrawn = drawn;
  return drawn;
}

// --- API ---------------------------------------------------------------------------------
async function api(path, body) {
  const r = await fetch(path, body === undefined ? {} : { method: "POST", headers: { "content-type": "application/json" }, body: JSON.stringify(body) });
  const j = await r.json().catch(() => ({ error: `HTTP ${r.status} without a JSON body` }));
  if (!r.ok) throw new Error(`${r.status}: ${j.error}${j.field ? ` (field ${j.field})` : ""}`);
  return j;
}

// --- generate tab ------------------------------------------------------------------------
let answer = null;
let upload = null; // {format, text|base64, name}

$("upload").addEventListener("change", async (e) => {
  const f = e.target.files[0];
  if (!f) { upload = null; $("upload-name").textContent = ""; return; }
  const format = f.name.toLowerCase().endsWith(".ply") ? "ply" : "obj";
  const bytes = new Uint8Array(await f.arrayBuffer());
  let bin = "";
  for (let i = 0; i < bytes.length; i += 0x8000) bin += String.fromCharCode(...bytes.subarray(i, i + 0x8000));
  upload = { format, base64: btoa(bin), name: f.name.replace(/\.[^.]*$/, "").slice(0, 64) || "upload" };
  $("upload-name").textContent = `upload: ${f.name} (${bytes.length} bytes); clear it to use the built-in object`;
});

async function generate() {
  state.drawn = false; state.error = null;
  const object = upload ? { mesh: upload } : { id: $("object").value };
  const body = { object, instruction: $("instruction").value, n: Number($("n").value), seed: Number($("seed").value) };
  status("generating…");
  try {
    const t = performance.now();
    answer = await api("/v1/grasps", body);
    let mesh = null;
    if (object.id) mesh = await api(`/v1/objects/${encodeURIComponent(object.id)}/mesh`);
    drawObject(mesh, answer.points, answer.affordance);
    state.grasps = answer.grasps.length;
    showGrasp(0);
    status(`${answer.grasps.length} grasps for "${answer.instruction}" on ${answer.object.id}: model ${answer.model_seconds.toFixed(2)} s, total ${((performance.now() - t) / 1000).toFixed(2)} s`);
  } catch (e) {
    state.error = String(e.message || e);
    status(`error: ${state.error}`);
  }
}

function fmt(v, unit, scale = 1, digits = 2) {
  return v === null || v === undefined ? "n/a" : `${(v * scale).toFixed(digits)}${unit}`;
}

function showGrasp(i) {
  if (!answer || !answer.grasps.length) return;
  const n = answer.grasps.length;
  state.current = ((i % n) + n) % n;
  const g = answer.grasps[state.current];
  const drawn = drawHand(answer.links, g.link_poses);
  $("counter").textContent = `grasp ${state.current + 1} / ${n}`;
  const m = g.metrics;
  $("metrics").innerHTML = [
    ["penetration", fmt(m.penetration_depth_m, " cm", 100)],
    ["hand points inside", m.hand_points_inside ?? "n/a"],
    ["object points in contact", m.contact_points],
    ["mean affordance at contacts", fmt(m.mean_affordance_at_contacts, "", 1, 3)],
    ["joint-limit excess", fmt(m.joint_limit_excess_rad, " rad", 1, 3)],
  ].map(([k, v]) => `<tr><td>${k}</td><td>${v}</td></tr>`).join("");
  render();
  state.drawn = drawn > 0;
}

$("generate").addEventListener("click", generate);
$("prev").addEventListener("click", () => (state.mode === "dataset" ? stepRow(-1) : showGrasp(state.current - 1)));
$("next").addEventListener("click", () => (state.mode === "dataset" ? stepRow(1) : showGrasp(state.current + 1)));

// --- dataset tab -------------------------------------------------------------------------
let datasetRows = null;

async function openDataset() {
  if (datasetRows) return;
  try {
    datasetRows = (await api("/v1/dataset")).rows;
    $("dataset-rows").innerHTML = datasetRows.map((r) => `<option value="${r.index}">${r.object_id} #${r.grasp_index}${r.functional ? " (functional)" : ""}</option>`).join("");
    state.datasetRows = datasetRows.length;
    if (datasetRows.length) { $("dataset-rows").value = "0"; await showRow(0); }
  } catch (e) {
    state.error = String(e.message || e);
    $("dataset-text").textContent = state.error;
  }
}

function esc(s) { return String(s).replace(/[&<>"]/g, (c) => ({ "&": "&amp;", "<": "&lt;", ">": "&gt;", '"': "&quot;" })[c]); }

async function showRow(i) {
  state.drawn = false;
  const d = await api(`/v1/dataset/${i}`);
  let mesh = null;
  try { mesh = await api(`/v1/objects/${encodeURIComponent(d.row.object_id)}/mesh`); } catch { mesh = null; }
  drawObject(mesh, d.points, d.row.affordance);
  const drawn = drawHand(d.links, d.link_poses);
  $("dataset-text").innerHTML =
    `<p>${esc(d.row.object_id)}, grasp ${d.row.grasp_index}, ${esc(d.row.split)}; penetration ${fmt(d.row.penetration_depth_m, " cm", 100)}; sim ${d.row.sim_six_success ? "success" : "failure"}</p>` +
    `<p><b>Descriptions</b></p><ol>${d.row.descriptions.map((s) => `<li>${esc(s)}</li>`).join("")}</ol>` +
    `<p><b>Instructions</b></p><ol>${d.row.instructions.map((s) => `<li>${esc(s)}</li>`).join("")}</ol>`;
  state.current = i;
  render();
  state.drawn = drawn > 0;
}

function stepRow(d) {
  if (!datasetRows?.length) return;
  const n = datasetRows.length, i = (((state.current + d) % n) + n) % n;
  $("dataset-rows").value = String(i);
  showRow(i);
}
$("dataset-rows").addEventListener("change", (e) => showRow(Number(e.target.value)));

for (const b of document.querySelectorAll(".tab")) {
  b.addEventListener("click", () => {
    state.mode = b.dataset.tab;
    for (const t of document.querySelectorAll(".tab")) t.classList.toggle("active", t === b);
    $("pane-generate").classList.toggle("hidden", state.mode !== "generate");
    $("pane-dataset").classList.toggle("hidden", state.mode !== "dataset");
    if (state.mode === "dataset") openDataset();
  });
}

// --- start -------------------------------------------------------------------------------
(async () => {
  resize();
  try {
    const [objects] = await Promise.all([api("/v1/objects"), loadHand()]);
    $("object").innerHTML = objects.objects.map((o) => `<option value="${esc(o.id)}">${esc(o.id)} (${esc(o.split)})</option>`).join("");
    state.objects = objects.objects.length;
    state.ready = true;
    status(`${objects.objects.length} built-in objects; hand loaded (${handLinks.length} links)`);
  } catch (e) {
    state.error = String(e.message || e);
    status(`error: ${state.error}`);
  }
})();
