// Plays a rapier-demo trajectory (trajectory.json): the chassis pose and the four wheel centres
// at 60 Hz over the two-track road. Query: ?file=NAME.json (default trajectory.json),
// ?t=SECONDS freezes the replay at that time (used by the screenshot test).
import * as THREE from 'three';

const params = new URLSearchParams(location.search);
const file = params.get('file') || 'trajectory.json';
const frozen = params.has('t') ? parseFloat(params.get('t')) : null;
const hud = document.getElementById('hud');

// Colours the screenshot test looks for (tests/replay.rs): the chassis body and the wheels are
// unlit, so these are their exact colours on screen.
const CHASSIS = 0xd01c1c;
const WHEEL = 0x202020;

function roadMesh(road, width, z, heights, color) {
  const n = heights.length;
  const pos = new Float32Array(n * 2 * 3);
  for (let i = 0; i < n; i++) {
    const x = road.x0 + i * road.dx;
    pos.set([x, heights[i], z - width / 2, x, heights[i], z + width / 2], i * 6);
  }
  const idx = [];
  for (let i = 0; i + 1 < n; i++) {
    const a = 2 * i, b = a + 1, c = a + 2, d = a + 3;
    idx.push(a, b, c, b, d, c);
  }
  const g = new THREE.BufferGeometry();
  g.setAttribute('position', new THREE.BufferAttribute(pos, 3));
  g.setIndex(idx);
  g.computeVertexNormals();
  return new THREE.Mesh(g, new THREE.MeshLambertMaterial({ color, side: THREE.DoubleSide }));
}

function frameAt(frames, t) {
  let lo = 0, hi = frames.length - 1;
  while (hi - lo > 1) {
    const mid = (lo + hi) >> 1;
    if (frames[mid].t <= t) lo = mid; else hi = mid;
  }
  return frames[lo];
}

async function main() {
  const res = await fetch(file, { cache: 'no-store' });
  if (!res.ok) throw new Error(`cannot load ${file}: HTTP ${res.status}`);
  const data = await res.json();
  const { car, road, frames } = data;

  const renderer = new THREE.WebGLRenderer({ antialias: true, preserveDrawingBuffer: true });
  renderer.setPixelRatio(1);
  renderer.setSize(innerWidth, innerHeight);
  document.body.appendChild(renderer.domElement);
  const scene = new THREE.Scene();
  scene.background = new THREE.Color(0xdfe8ef);
  scene.add(new THREE.HemisphereLight(0xffffff, 0x556677, 1.2));
  const sun = new THREE.DirectionalLight(0xffffff, 1.5);
  sun.position.set(-5, 10, -4);
  scene.add(sun);
  const camera = new THREE.PerspectiveCamera(40, innerWidth / innerHeight, 0.05, 500);

  // Road: the two tracks and the strip between them, a little below the tracks.
  scene.add(roadMesh(road, 0.8, road.track_z[0], road.left, 0x6b6b6b));
  scene.add(roadMesh(road, 0.8, road.track_z[1], road.right, 0x6b6b6b));
  const mid = road.left.map((h, i) => Math.min(h, road.right[i]) - 0.01);
  scene.add(roadMesh(road, road.track_z[1] - road.track_z[0] - 0.8, 0, mid, 0x8a8f7a));

  // Chassis: a body box in the chassis frame (unlit, so its colour is exact on screen).
  const chassis = new THREE.Group();
  const len = car.wheelbase + 1.2, wid = car.track - 0.35;
  const body = new THREE.Mesh(new THREE.BoxGeometry(len, 0.35, wid),
    new THREE.MeshBasicMaterial({ color: CHASSIS }));
  body.position.set(0, 0.25, 0);
  chassis.add(body);
  const cabin = new THREE.Mesh(new THREE.BoxGeometry(len * 0.5, 0.35, wid * 0.9),
    new THREE.MeshLambertMaterial({ color: 0x9fc3e0 }));
  cabin.position.set(-0.15, 0.6, 0);
  chassis.add(cabin);
  scene.add(chassis);

  const wheels = [];
  for (let i = 0; i < 4; i++) {
    const w = new THREE.Mesh(new THREE.CylinderGeometry(car.wheel_radius, car.wheel_radius, 0.22, 24),
      new THREE.MeshBasicMaterial({ color: WHEEL }));
    w.rotation.x = Math.PI / 2;
    scene.add(w);
    wheels.push(w);
  }

  const t0 = frames[0].t, t1 = frames[frames.length - 1].t;
  const start = performance.now();
  function draw() {
    const t = frozen !== null ? Math.min(Math.max(frozen, t0), t1)
      : t0 + ((performance.now() - start) / 1000) % (t1 - t0 + 1e-9);
    const f = frameAt(frames, t);
    chassis.position.set(f.p[0], f.p[1], f.p[2]);
    chassis.quaternion.set(f.q[0], f.q[1], f.q[2], f.q[3]);
    for (let i = 0; i < 4; i++) wheels[i].position.set(f.w[i][0], f.w[i][1], f.w[i][2]);
    camera.position.set(f.p[0] - 4.5, f.p[1] + 2.2, f.p[2] - 6.5);
    camera.lookAt(f.p[0], f.p[1], f.p[2]);
    renderer.render(scene, camera);
    const n = f.n.map((v) => v.toFixed(0)).join(' / ');
    hud.textContent = `${data.title}\nt = ${f.t.toFixed(2)} s   tyre loads fl/fr/rl/rr: ${n} N`;
    // Keep drawing (a frozen replay too: a headless compositor may need a few frames).
    frames_drawn += 1;
    if (frames_drawn === 3) document.title = 'replay ready';
    requestAnimationFrame(draw);
  }
  let frames_drawn = 0;
  draw();
  addEventListener('resize', () => {
    renderer.setSize(innerWidth, innerHeight);
    camera.aspect = innerWidth / innerHeight;
    camera.updateProjectionMatrix();
  });
}

main().catch((e) => { hud.textContent = 'error: ' + e.message; document.title = 'replay error'; });
